"""requirements/constraints.txt pins everything `make test` installs (issue #10 §1)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NAME = re.compile(r"^\s*([A-Za-z0-9][A-Za-z0-9._-]*)")


def _norm(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _pins() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "requirements" / "constraints.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, sep, version = line.partition("==")
            assert sep and re.fullmatch(r"[0-9][0-9A-Za-z.+!-]*", version), line
            pins[_norm(name)] = version
    return pins


def _requested() -> set[str]:
    names = set()
    for f in ("test.txt", "bench.txt"):
        for line in (ROOT / "requirements" / f).read_text().splitlines():
            if line.strip() and not line.startswith("#"):
                names.add(_norm(NAME.match(line).group(1)))
    for key in ("dependencies", "plot", "cli"):  # what `make test` installs of pyproject.toml
        for req in _toml_list(key):
            names.add(_norm(NAME.match(req).group(1)))
    return names


def _toml_list(key: str) -> list[str]:
    """The strings of ``key = [...]`` in pyproject.toml (tomllib needs Python 3.11)."""
    text = (ROOT / "pyproject.toml").read_text()
    body = re.search(rf"^{key} = \[(.*?)\]", text, flags=re.M | re.S)
    assert body, key
    return re.findall(r'"([^"]+)"', body.group(1))


def test_every_requested_package_is_pinned_exactly():
    pins = _pins()
    missing = _requested() - set(pins)
    assert not missing, f"not in requirements/constraints.txt (run `make lock`): {missing}"
    assert "posekit" not in pins  # the project itself is never pinned


def test_the_library_requirement_stays_open_and_make_uses_the_pins():
    assert _toml_list("dependencies") == [d for d in _toml_list("dependencies") if ">=" in d]
    assert any(re.fullmatch(r"numpy>=[0-9.]+", d) for d in _toml_list("dependencies"))
    makefile = (ROOT / "Makefile").read_text()
    assert "LOCK   := requirements/constraints.txt" in makefile
    assert makefile.count("$(PIP)") >= 2 and "-c $(LOCK)" in makefile
    assert "\nlock:" in makefile
