"""example-robot-data's URDFs and pinocchio's FK and frame Jacobians (test dependencies)."""

from __future__ import annotations

import sysconfig
from pathlib import Path

import numpy as np
import pinocchio as pin

ERD = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
URDF = {
    "panda": ERD / "panda_description/urdf/panda.urdf",
    "ur5": ERD / "ur_description/urdf/ur5_robot.urdf",
    "ur10": ERD / "ur_description/urdf/ur10_robot.urdf",
}
PIN_FRAMES = {"base": pin.WORLD, "base_aligned": pin.LOCAL_WORLD_ALIGNED, "tool": pin.LOCAL}


class Pin:
    """One URDF in pinocchio: FK of a frame relative to another, and frame Jacobians."""

    def __init__(self, path: Path) -> None:
        assert path.is_file(), f"example-robot-data's {path} is missing (requirements/test.txt)"
        self.model = pin.buildModelFromUrdf(str(path))
        self.data = self.model.createData()

    def _q(self, q: np.ndarray) -> np.ndarray:
        full = np.zeros(self.model.nq)  # the chain's joints come first in these URDFs
        full[: len(q)] = q
        return full

    def fk(self, q: np.ndarray, frame: str, ref: str | None = None) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, self._q(q))
        X = self.data.oMf[self.model.getFrameId(frame)]
        if ref is not None:
            X = self.data.oMf[self.model.getFrameId(ref)].actInv(X)
        return np.array(X.homogeneous)

    def jacobian(self, q: np.ndarray, frame: str, kind: str, n: int) -> np.ndarray:
        """``(6, n)`` in posekit's twist order (omega, v); pinocchio's rows are (v, omega)."""
        J = pin.computeFrameJacobian(
            self.model, self.data, self._q(q), self.model.getFrameId(frame), PIN_FRAMES[kind]
        )
        return np.array(J)[[3, 4, 5, 0, 1, 2], :n]
