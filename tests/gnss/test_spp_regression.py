"""spp stays what it was: fixes within 5e-8 m of the recorded ones (issue 15's speed work).

``tests/data/gnss/spp_reference.npz`` holds the output of ``spp`` as of commit aa3c089 (before
the speed work on the positioning path), written by running this file as a script
(``python tests/gnss/test_spp_regression.py``), for the 0759 files in six configurations
(L1 Klobuchar + Saastamoinen, iono-free, each correction off, a 150 m blunder without and with RAIM) and
for 300 synthetic epochs × 10 satellites (noise-free, and with 1 m of noise, blunders and RAIM). The speed work
may reorder floating-point operations. The fixes are only defined to the round-off floor of
the pseudorange arithmetic (ulp(2e7 m) = 3.7e-9 m per range; measured on the recorded code: a
1-ulp nudge of the start moves the 0759 fixes by up to 1.1e-8 m, the clock by 0.9e-8 m), so a
tolerance of 1e-9 m would test the last bits of one machine's LAPACK; positions, clocks,
residuals and delays are held to FLOOR = 5e-8 m (~4x that floor, 1e-14 of the coordinates),
DOP to 1e-9 relative, masks and reasons exactly.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from gnss_helpers import CASES, DATA, NAV, OBS, _run
from posekit.gnss import read_nav, read_obs

FILE = DATA / "spp_reference.npz"
METRES = ("position", "clock_bias", "residuals", "tropo_delay")
EXACT = ("success", "reason", "used", "excluded")
FLOOR = 5e-8  # m, see the module docstring


def _fields(r) -> dict[str, np.ndarray]:
    out = {k: np.asarray(getattr(r, k)) for k in METRES + EXACT}
    out.update({f"dop_{k}": np.asarray(v) for k, v in vars(r.dop).items()})
    return out


@pytest.fixture(scope="module")
def reference():
    with np.load(FILE) as z:
        return {k: z[k] for k in z.files}


# Epochs whose verdict changed on purpose since the recording, with the verdict they have now:
# - noisy 175 (session 13): a 200 m blunder in a 6-satellite epoch; excluding it and excluding
#   another satellite both pass with 1 degree of freedom (χ²/dof 0.52 and 0.47), 336 m apart.
#   The recorded fix was the right one only because the wrong one's height (-212 m) was below
#   Saastamoinen's old -100 m end; the blunder is not identified, so the epoch fails.
CHANGED = {("noisy", 175): "residual_test"}


@pytest.mark.parametrize("case", CASES)
def test_spp_equals_the_recorded_fixes(case, obs, nav, reference):
    fix = _run(case, obs, nav)
    changed = [i for (c, i) in CHANGED if c == case]
    for i in changed:
        assert fix.reason[i] == CHANGED[case, i] and not fix.success[i]
    got = {k: np.delete(v, changed, axis=0) for k, v in _fields(fix).items()}
    for key, value in got.items():
        want = np.delete(reference[f"{case}/{key}"], changed, axis=0)
        assert value.shape == want.shape, key
        if key in EXACT:
            np.testing.assert_array_equal(value, want, err_msg=f"{case} {key}")
        elif key in METRES:
            np.testing.assert_allclose(value, want, rtol=0, atol=FLOOR, err_msg=f"{case} {key}")
        else:  # DOP: relative
            np.testing.assert_allclose(value, want, rtol=1e-9, atol=1e-12, err_msg=f"{case} {key}")
    if case == "blunder":
        assert (reference[f"{case}/reason"] == "residual_test").sum() == 1
    if case in ("raim_blunder", "noisy"):  # the recorded cases do exercise the exclusion
        assert reference[f"{case}/excluded"].sum() >= 1


def _write() -> None:
    obs, nav = read_obs(OBS), read_nav(NAV)
    data = {}
    for case in CASES:
        for key, value in _fields(_run(case, obs, nav)).items():
            data[f"{case}/{key}"] = value.astype(str) if key == "reason" else value
    np.savez_compressed(FILE, **data)
    print(f"wrote {FILE} ({FILE.stat().st_size} bytes)")


if __name__ == "__main__":
    _write()
