"""posekit.plot without matplotlib says how to get it; posekit itself never loads it."""

import subprocess
import sys


def test_missing_matplotlib_names_the_extra():
    code = (
        "import sys; sys.modules['matplotlib'] = None\n"
        "import posekit\n"
        "try:\n    import posekit.plot\nexcept ImportError as e:\n    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "pip install posekit[plot]" in out.stdout


def test_import_posekit_does_not_load_matplotlib():
    code = "import sys, posekit, posekit.frames, posekit.kinematics; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
