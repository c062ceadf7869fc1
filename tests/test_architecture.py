"""The layering of design.md, held by walking the imports; and a light `import posekit`."""

import ast
import re
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "posekit"
# lower number = lower layer; a module may import only from layers <= its own
LAYER = {
    "_array": 0,
    "_options": 0,  # the keyword flags and choices of the public API (one check)
    "_record": 0,
    "_cores": 0,
    "_labels_text": 0,  # two frame names written as one (imports nothing)
    "errors": 0,
    "_files": 0,
    "ops": 1,
    "_fast": 1,  # the compiled twins of ops kernels (numba, optional), dispatched from ops
    "groups": 2,
    "frames": 3,
    "_stamped": 3,
    "_stamped_flat": 3,  # the stamped graph's Python-float kernels (imports ops only)
    "kinematics": 4,
    "geodesy": 4,
    "gnss": 5,
    "trajectory": 5,  # beside gnss: above kinematics/geodesy, below plot
    "dask": 5.5,  # above gnss/trajectory, below plot and cli
    "plot": 6,
    "cli": 7,
}
OPTIONAL = {"matplotlib", "scipy", "rich", "tqdm", "dask", "pyproj", "pymap3d", "roboticstoolbox"}
OPTIONAL |= {"numba"}
# modules imported only lazily (inside a function of their parent) that may import an optional
# library at their top: posekit._fast loads _kernels (numba) on the first large batch call
LAZY_MODULES = {("_fast", "_kernels.py"), ("_fast", "_geodesy.py"), ("_fast", "_chain.py")}
LAZY_MODULES |= {("_fast", "_lie.py")}  # the Lie kernels: imported by _kernels only
LAZY_MODULES |= {("_fast", "_gnss.py")}  # the GNSS kernels: imported by _kernels on first use
LAZY_MODULES |= {("_fast", "_parallel.py")}  # the two-core kernels: on the first big batch
LAZY_MODULES |= {("_fast", "_chain_frame.py")}  # the chain kernels' frames: by _chain only
# the kernel families and what they share (and the vector-register product, _lanes): imported
# by _kernels (and _parallel) only
LAZY_MODULES |= {("_fast", f"_{m}.py") for m in ("shared", "quat", "rotvec", "apply", "lanes")}


def _layer(parts):
    return LAYER.get(parts[0], 8 if parts[0] == "__init__" else None)


def _imports(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module:
            yield node.module, node
        elif isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node


def _module_level(tree):
    """Every node not inside a function body (module level, including inside try/if/with)."""
    todo = list(tree.body)
    while todo:
        node = todo.pop()
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            continue
        yield node
        todo.extend(ast.iter_child_nodes(node))


def test_imports_only_point_down():
    problems = []
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC).with_suffix("").parts
        own = _layer(rel)
        if own is None:
            continue
        for module, _ in _imports(path):
            if module == "posekit" and rel[0] not in ("__init__", "cli"):  # the root re-exports all
                problems.append(f"{'/'.join(rel)} imports the package root")
                continue
            if not module.startswith("posekit."):
                continue
            target = _layer(module.split(".")[1:])
            if target is not None and target > own and rel[0] != "__init__":
                problems.append(f"{'/'.join(rel)} imports {module}")
    assert not problems, problems


def test_optional_libraries_only_inside_functions_below_plot_and_cli():
    problems = []
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC).parts
        if rel[0] in ("plot", "cli") or rel in LAZY_MODULES:
            continue
        for node in _module_level(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            problems += [f"{path.name}: {n}" for n in names if n.split(".")[0] in OPTIONAL]
    assert not problems, problems


def test_the_checks_catch_what_they_should(tmp_path):
    """The walkers above see a root import and a guarded module-level import."""
    bad = tmp_path / "bad.py"
    bad.write_text(
        "from posekit import SE3\ntry:\n    import scipy\nexcept ImportError:\n    pass\n"
    )
    assert any(m == "posekit" for m, _ in _imports(bad))
    found = [n for n in _module_level(ast.parse(bad.read_text())) if isinstance(n, ast.Import)]
    assert [a.name for n in found for a in n.names] == ["scipy"]


def test_import_posekit_loads_numpy_and_nothing_heavy():
    code = "import sys, posekit; print(','.join(sorted(m.split('.')[0] for m in sys.modules)))"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    loaded = set(out.strip().split(","))
    assert "numpy" in loaded
    assert not (loaded & OPTIONAL), loaded & OPTIONAL


def test_every_dispatched_kernel_is_registered_and_every_registered_one_dispatched():
    """The names ``kernel("name", ...)`` (``_compiled("name", ...)`` in gnss, ``ACTIVE.get(...)``
    on the hottest calls) asks for anywhere in the library are exactly the compiled registry's
    (``_fast/_kernels.py`` builds it from the family modules): a kernel lost in a
    reorganisation would silently leave its op on numpy."""
    from posekit import _fast

    pattern = re.compile(r"(?:\bkernel|\b_compiled|\bACTIVE\.get)\(\"(\w+)\"")
    asked = {name for path in SRC.rglob("*.py") for name in pattern.findall(path.read_text())}
    registered = set(_fast.load())
    assert registered, "numba is part of the test environment (requirements/test.txt)"
    assert asked == registered, (sorted(asked - registered), sorted(registered - asked))
