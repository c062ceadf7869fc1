"""solve_position lives in posekit.gnss; the old posekit.geodesy names are refused with the new
place, no meta-path finder or upward import serves them, and geodesy imports nothing above."""

import re
import subprocess
import sys

import pytest

import posekit as pk
import posekit.geodesy as geodesy
import posekit.gnss.solve as solve


def test_the_names_of_gnss_are_one_object_each():
    from posekit.gnss import DOP, PositionFix, solve_position

    assert solve_position is solve.solve_position is pk.solve_position is pk.gnss.solve_position
    assert DOP is solve.DOP and PositionFix is solve.PositionFix
    assert solve.__name__ == solve.__spec__.name == "posekit.gnss.solve"


@pytest.mark.parametrize(
    ("name", "new"),
    [
        ("solve_position", "posekit.gnss.solve_position (or posekit.solve_position)"),
        ("DOP", "posekit.gnss.DOP"),
        ("PositionFix", "posekit.gnss.PositionFix"),
        ("gnss", "posekit.gnss"),
    ],
)
def test_old_geodesy_names_say_where_they_moved(name, new):
    with pytest.raises(AttributeError, match=re.escape(f"moved to posekit.gnss; use {new}")):
        getattr(geodesy, name)
    assert not hasattr(geodesy, name)  # an AttributeError: hasattr and dir-walking tools are safe
    with pytest.raises(ImportError):
        exec(f"from posekit.geodesy import {name}", {})


def test_other_missing_names_are_a_plain_attribute_error():
    with pytest.raises(AttributeError, match=r"has no attribute 'nope'$"):
        geodesy.nope  # noqa: B018


def test_old_module_path_is_gone_and_no_finder_is_installed():
    code = (
        "import sys, posekit\n"
        "mods = [getattr(f, '__module__', '') or type(f).__module__ for f in sys.meta_path]\n"
        "assert not [m for m in mods if m.startswith('posekit')], mods\n"
        "try:\n    import posekit.geodesy.gnss\nexcept ModuleNotFoundError as e:\n"
        "    print(e.name)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "posekit.geodesy.gnss"


def test_importing_geodesy_does_not_load_gnss():
    code = "import sys, posekit.geodesy; print('posekit.gnss' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_import_posekit_gnss_loads_numpy_only():
    heavy = "{'matplotlib', 'scipy', 'pandas', 'xarray', 'georinex'}"
    code = f"import sys, posekit.gnss; print(sorted({{m.split('.')[0] for m in sys.modules}} & {heavy}))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
