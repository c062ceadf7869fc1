"""spp inverts the forward model (simulate) to a tenth of a millimetre, batched."""

from __future__ import annotations

import numpy as np

from gnss_helpers import REFERENCE
from posekit.gnss import spp
from posekit.gnss.simulate import simulate


def test_spp_inverts_the_forward_model(nav):
    tow = 518400.0 + np.arange(0.0, 3600.0, 7.0)
    bias = np.linspace(-3e5, 3e5, tow.size)  # ±1 ms of receiver clock
    obs = simulate(nav, REFERENCE, 1316, tow, clock_bias=bias, elevation_mask=np.deg2rad(10))
    for iono in ("klobuchar", "iono-free"):
        r = spp(obs, nav, iono=iono)
        assert r.success.all()
        np.testing.assert_allclose(
            r.position, np.broadcast_to(REFERENCE, r.position.shape), rtol=0, atol=2e-4
        )
        np.testing.assert_allclose(r.clock_bias, bias, rtol=0, atol=2e-4)
        assert np.nanmax(np.abs(r.residuals)) < 1e-3


def test_noise_averages_as_least_squares_predicts(nav):
    tow = 518400.0 + np.arange(0.0, 3600.0, 3.0)
    obs = simulate(nav, REFERENCE, 1316, tow, elevation_mask=np.deg2rad(10), noise=1.0, seed=3)
    r = spp(obs, nav, iono="klobuchar", raim=False)
    err = np.linalg.norm(r.position - REFERENCE, axis=-1)
    pdop = r.dop.pdop[r.success]
    # σ_3D ≈ PDOP·σ for equal weights; the elevation weights change it by tens of percent
    ratio = np.sqrt(np.mean(err[r.success] ** 2)) / np.mean(pdop)
    assert 0.6 < ratio < 1.6
