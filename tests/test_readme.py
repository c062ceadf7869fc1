"""The README's and the docs' examples run as written."""

import re
import shlex
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_blocks_run(capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "('world', 'gripper')" in out
    assert "Did you mean" in out


def test_docs_python_blocks_run(capsys):
    for page in sorted((README.parent / "docs").glob("*.md")):
        blocks = re.findall(r"```python\n(.*?)```", page.read_text(), flags=re.S)
        namespace: dict = {}
        for code in blocks:  # blocks of one page share a namespace, like a notebook
            exec(compile(code, str(page), "exec"), namespace)
    assert "X_CB.inv() gives X_BC" in capsys.readouterr().out


def test_readme_command_lines_run(capsys):
    from posekit.cli.main import main

    blocks = re.findall(r"```sh\n(.*?)```", README.read_text(), flags=re.S)
    lines = [ln for b in blocks for ln in b.splitlines() if ln.startswith("posekit ")]
    assert len(lines) >= 4
    for line in lines:
        assert main(shlex.split(line, comments=True)[1:]) == 0, line  # as sh reads it
    assert "T_6^0" in capsys.readouterr().out


def test_ik_help_names_the_closed_form_robots_among_all(capsys):
    """`posekit ik --help` names every robot (ik solves those without a closed form
    numerically) and which of them have the closed form's eight branches."""
    import pytest

    from posekit.cli.main import main
    from posekit.cli.robots import CLOSED_FORM_NAMES, ROBOTS
    from posekit.kinematics.robots import NAMED

    with pytest.raises(SystemExit):
        main(["ik", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    closed = sorted(n for n, make in NAMED.items() if hasattr(make(), "ik"))
    assert closed == list(CLOSED_FORM_NAMES) == ["puma560", "ur10", "ur5"]
    assert f"With a closed form ({', '.join(closed)}): all eight branches" in text
    assert f"robot name ({', '.join(sorted(ROBOTS))})" in text


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens."""
    text = re.sub(r"[`*]|\[|\]\([^)]*\)", "", heading).strip().lower()
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def test_links_between_pages_resolve():
    """Every relative link of the README and docs/ names a file that exists, and every
    `#anchor` a heading of that page."""
    pages = [README, *sorted((README.parent / "docs").glob("*.md"))]
    bad = []
    for page in pages:
        text = re.sub(r"```.*?```|`[^`\n]*`", "", page.read_text(), flags=re.S)
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"[a-z]+:", target):
                continue
            path, _, anchor = target.partition("#")
            file = (page.parent / path).resolve() if path else page
            if not file.exists():
                bad.append(f"{page.name}: {target} (no such file)")
            elif anchor and file.suffix == ".md":
                heads = re.findall(r"^#+ (.*)$", file.read_text(), flags=re.M)
                if anchor not in {_slug(h) for h in heads}:
                    bad.append(f"{page.name}: {target} (no such heading)")
    assert not bad, bad


def test_every_public_name_is_documented():
    """Each name in `posekit.__all__` and the subpackages' `__all__` appears in the README or
    a docs page (performance.md aside), spelled as exported."""
    import importlib

    text = "\n".join(
        p.read_text()
        for p in [README, *sorted((README.parent / "docs").glob("*.md"))]
        if p.name != "performance.md"
    )
    packages = ["posekit", "posekit.errors", "posekit.groups", "posekit.geodesy", "posekit.gnss"]
    packages += ["posekit.kinematics", "posekit.trajectory", "posekit.plot", "posekit.dask"]
    missing = [
        f"{name}.{attr}"
        for name in packages
        for attr in importlib.import_module(name).__all__
        if not re.search(rf"(?<![\w.]){re.escape(attr)}\b|\.{re.escape(attr)}\b", text)
    ]
    assert not missing, missing


def test_jacobian_rows_are_omega_then_v_as_the_conventions_say():
    """docs/conventions.md said "linear velocity, then angular"; the rows are (ω, v). Joint 1 of
    the Puma at q = 0 turns about z0 through the origin; the tool point is p = (0.43, 0.15, 0.49)
    (kinematics.md): base column (w, o × w) = (0, 0, 1, 0, 0, 0), base_aligned (w, w × p)."""
    import numpy as np

    import posekit as pk

    text = (README.parent / "docs" / "conventions.md").read_text()
    assert "rows `(ω, v)`" in text and "linear velocity, then angular" not in text
    robot = pk.puma560()
    w, p = np.array([0.0, 0.0, 1.0]), np.array([0.43, 0.15, 0.49])
    np.testing.assert_allclose(robot.jacobian(robot.qz)[:, 0], [0, 0, 1, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(
        robot.jacobian(robot.qz, frame="base_aligned")[:, 0], [*w, *np.cross(w, p)], atol=1e-15
    )
