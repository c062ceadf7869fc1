"""RAIM-FDE of :func:`posekit.gnss.positioning.spp` (RTKLIB's ``raim_fde``, with a rule for
exclusions it cannot tell apart: their posterior probabilities) and the validation χ² test it
shares with the fix.

Works on the per-epoch fix dictionaries of ``positioning._Model.iterate`` (``model`` here: any
object with that ``iterate`` and ``valid``); loops over satellite columns, never over epochs.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from posekit.gnss._chi2 import chi2_999
from posekit.gnss.wls import norm

__all__ = ["PER_EPOCH", "RESIDUAL_TEST", "chi2_fails", "raim"]

#: the per-epoch fields of a fix, copied from an exclusion's fix where it is kept
PER_EPOCH = ("position", "clock_bias", "residuals", "w", "reason", "az", "el", "iono", "tropo")
RESIDUAL_TEST = "residual_test"

# RAIM: the blunder counts as identified when the exclusions whose fixes lie elsewhere carry at
# most this posterior probability. Each passing exclusion j is the hypothesis "satellite j is
# the blunder", of likelihood ∝ exp(−χ²_j / 2) (the blunder profiled out; equal priors), so
# P(j) = exp(−Δχ²_j / 2) / Σ exp(−Δχ²_i / 2) with Δχ² from the kept (smallest χ²/dof)
# exclusion; "elsewhere": more than σ_j + σ_k apart. Chosen by simulation (session 17: 6-8
# satellites, one blunder of 10-200 m, noise 1-5 m, 18,000 seeded epochs; docs/gnss.md): at
# 0.45, fewer wrong exclusions (3.7 % -> 3.2 % of the RAIM epochs) and fewer refusals of a
# right one (3.6 % -> 3.3 %) than the rule it replaced (χ²/dof within 1, fixes > 3 (σ_j + σ_k)
# apart, which kept wrong fixes 40-160 m off). With two candidates it is Δχ² < 2 ln(0.55/0.45)
# = 0.40: the 200 m blunder of a 6-satellite epoch (χ²/dof 0.47 and 0.52, 336 m apart) is one.
_RISK = 0.45


def chi2_fails(fix: dict[str, Any]) -> np.ndarray:
    """RTKLIB's ``valsol`` χ² test: Σ w r² over the used satellites > χ²(0.999, n − 4)."""
    w = fix["w"]
    used = (w > 0) & (fix["reason"] == "")[:, None]
    r = np.where(used, fix["residuals"], 0.0)
    nv = np.sum(used, axis=-1)
    with np.errstate(invalid="ignore"):
        return (nv > 4) & ~(np.sum(w * r * r, axis=-1) <= chi2_999(nv - 4))


def raim(
    model: Any, fix: dict[str, Any], rows: np.ndarray, mask: float, gdop: float,
    below_mask: bool = False,
) -> None:  # fmt: skip
    """RAIM-FDE on the failing epochs ``rows`` (whatever the reason: a gross blunder can drag
    the iterate so far that too few satellites stay above the mask): solve without each
    observed satellite in turn (a loop over satellite columns), keep the passing exclusion
    with the smallest χ²/dof among those with at least 5 satellites (RTKLIB's ``raim_fde``:
    4 fit exactly, so every exclusion that leaves 4 passes and one would be kept at random).
    With ``below_mask`` only fixes at which the left-out satellite is below the mask count, 4
    satellites included (the epoch's own fix, as any 4-satellite epoch), and nothing is marked
    excluded (the mask dropped it)."""
    if rows.size == 0:  # (with no satellite columns at all, argmin below had nothing to take)
        return
    S = fix["w"].shape[-1]
    best = np.full(rows.size, np.inf)
    at_j = np.full((rows.size, S, 3), np.nan)  # each passing exclusion's fix, its χ², χ²/dof, σ
    chi_j, score_j = np.full((rows.size, S), np.inf), np.full((rows.size, S), np.inf)
    sigma_j = np.full((rows.size, S), np.nan)
    for j in range(S):
        keep = np.ones((rows.size, S))
        keep[:, j] = 0.0
        f = model.iterate(mask, gdop, rows, keep)
        r = np.where(f["w"] > 0, f["residuals"], 0.0)
        dof = np.sum(f["w"] > 0, -1) - 4
        chi = np.sum(f["w"] * r * r, -1)
        score = chi / np.maximum(dof, 1)
        passes = (f["reason"] == "") & ~chi2_fails(f) & model.valid[rows, j]
        passes &= f["el"][:, j] < mask if below_mask else dof >= 1
        at_j[passes, j], chi_j[passes, j] = f["position"][passes], chi[passes]
        score_j[passes, j] = score[passes]
        sigma_j[passes, j] = _position_sigma(f)[passes]
        ok = passes & (score < best)
        best[ok] = score[ok]
        at = rows[ok]
        for key in PER_EPOCH:
            fix[key][at] = f[key][ok]
        for key in fix["dop"]:
            fix["dop"][key][at] = f["dop"][key][ok]
        fix["excluded"][at] = False
        fix["excluded"][at, j] = not below_mask
    # the exclusions whose fixes lie elsewhere are too probable: which satellite is the blunder
    # is not known (with 1 degree of freedom a blunder can hide in the position), no fix
    ambiguous = rows[_misidentified(chi_j, score_j, at_j, sigma_j) > _RISK]
    fix["reason"][ambiguous] = RESIDUAL_TEST
    fix["excluded"][ambiguous] = False


def _misidentified(
    chi: np.ndarray, score: np.ndarray, at: np.ndarray, sigma: np.ndarray
) -> np.ndarray:
    """The posterior probability ``(n,)`` that the blunder is a satellite whose exclusion's fix
    lies more than ``σ_j + σ_k`` from the kept one ``k`` (smallest χ²/dof): ``exp(−Δχ²/2)``
    over all passing exclusions (``chi``, ``score`` inf where one did not pass; 0 where none)."""
    k = np.argmin(score, axis=-1)[:, None]
    with np.errstate(invalid="ignore", over="ignore"):  # nothing passed: inf - inf, NaN fixes
        dchi = chi - np.take_along_axis(chi, k, 1)
        like = np.where(np.isfinite(chi), np.exp(-0.5 * np.maximum(dchi, 0.0)), 0.0)
        d = norm(at - np.take_along_axis(at, k[..., None], 1))
        apart = d > sigma + np.take_along_axis(sigma, k, 1)  # (the kept one: d = 0, not apart)
        total = np.sum(like, axis=-1)
        return np.where(total > 0, np.sum(np.where(apart, like, 0.0), -1) / total, 0.0)


def _position_sigma(f: dict[str, Any]) -> np.ndarray:
    """A generous 1-σ of each fix's position (m): PDOP times the largest σ of a used range."""
    with np.errstate(divide="ignore", invalid="ignore"):  # a failed fix: NaN (inf DOP · 0)
        var = np.where(f["w"] > 0, 1.0 / f["w"], 0.0)
        return np.asarray(f["dop"]["pdop"]) * np.sqrt(np.max(var, axis=-1))
