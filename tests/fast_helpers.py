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


def both(fn: Callable[..., Any], *args: Any, **kw: Any) -> tuple[Any, Any]:
    """``fn(*args, **kw)`` on the numpy path, then on the compiled path."""
    _fast.disable()
    try:
        ref = fn(*args, **kw)
    finally:
        _fast.enable()
    return ref, fn(*args, **kw)
