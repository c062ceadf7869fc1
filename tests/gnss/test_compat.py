"""solve_position moved to posekit.gnss; its old names work, and geodesy imports nothing above."""

import subprocess
import sys

import posekit as pk
import posekit.gnss.solve as solve


def test_old_and_new_names_are_the_same_objects():
    import posekit.geodesy.gnss as old_module
    from posekit.geodesy.gnss import solve_position as old_function

    import posekit.geodesy as geodesy
    from posekit.geodesy import DOP, PositionFix, solve_position

    assert old_module is solve and geodesy.gnss is solve
    assert solve_position is old_function is pk.solve_position is pk.gnss.solve_position
    assert DOP is solve.DOP and PositionFix is solve.PositionFix
    assert solve.__name__ == "posekit.gnss.solve" and solve.__spec__.name == "posekit.gnss.solve"


def test_importing_geodesy_does_not_load_gnss():
    code = "import sys, posekit.geodesy; print('posekit.gnss' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_old_module_path_first_in_a_fresh_process():
    code = (
        "from posekit.geodesy.gnss import solve_position; import posekit.gnss as g;"
        "print(g.solve_position is solve_position)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"


def test_import_posekit_gnss_loads_numpy_only():
    heavy = "{'matplotlib', 'scipy', 'pandas', 'xarray', 'georinex'}"
    code = f"import sys, posekit.gnss; print(sorted({{m.split('.')[0] for m in sys.modules}} & {heavy}))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
