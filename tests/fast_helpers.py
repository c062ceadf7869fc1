"""Helpers of the tests that hold the compiled path (``posekit[fast]``) equal to numpy."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest

from posekit import _fast


def compiled_kernels(*names: str) -> Any:
    """A module-scoped autouse fixture: the compiled kernels loaded (numba is in the test
    environment, so they must be), ``names`` among them; the compiled path on afterwards."""

    @pytest.fixture(autouse=True, scope="module")
    def compiled() -> Any:
        assert _fast.load(), "numba is part of the test environment (requirements/test.txt)"
        assert set(names) <= set(_fast.load())
        yield
        _fast.enable()

    return compiled


def compiled_on() -> Any:
    """A module-scoped autouse fixture: the compiled kernels loaded and on for the module (its
    tests compare both paths, whatever POSEKIT_NO_COMPILE says), then as they were before."""

    @pytest.fixture(autouse=True, scope="module")
    def compiled() -> Any:
        assert _fast.load(), "numba is part of the test environment (requirements/test.txt)"
        was = _fast._STATE["enabled"]
        _fast.enable()
        yield
        _fast.enable() if was else _fast.disable()

    return compiled


def compiled_solver(*ready: str) -> Any:
    """A module-scoped autouse fixture for the serial-chain tests: the compiled kernels loaded
    and on, one Puma batch solved so that from then on every batch size (one target too) uses
    the compiled solver, the chain kernels ``ready`` (e.g. ``"chain_solve"``) compiled."""

    @pytest.fixture(autouse=True, scope="module")
    def compiled() -> Any:
        import posekit as pk
        from posekit.kinematics.chain import _ready

        assert _fast.load(), "numba is part of the test environment (requirements/test.txt)"
        _fast.enable()
        puma = pk.puma560()
        puma.ik_numeric(puma.fk_matrix(puma.random_q(0, 130)), tol=1e-9, rng=0)
        assert all(_ready(name) for name in ready)
        yield
        _fast.enable()

    return compiled


def on_path(path: str, fn: Callable[..., Any], *args: Any, **kw: Any) -> Any:
    """``fn(*args, **kw)`` on the ``"numpy"`` or the ``"compiled"`` path (compiled on
    afterwards)."""
    (_fast.disable if path == "numpy" else _fast.enable)()
    try:
        return fn(*args, **kw)
    finally:
        _fast.enable()


def both(fn: Callable[..., Any], *args: Any, **kw: Any) -> tuple[Any, Any]:
    """``fn(*args, **kw)`` on the numpy path, then on the compiled path."""
    _fast.disable()
    try:
        ref = fn(*args, **kw)
    finally:
        _fast.enable()
    return ref, fn(*args, **kw)
