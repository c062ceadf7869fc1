"""Every URDF of example-robot-data against pinocchio: FK and the tool-frame Jacobian.

For each file, the chains from the root to (up to) four leaf links, at seeded random joint
values within the limits and at both limits: revolute, continuous (pinocchio's (cos, sin)
joints), prismatic (TIAGo's torso) and fixed joints, origins with rpy at +-pi/2, non-unit and
general axes, as the files write them. Chains through a ``<mimic>`` joint are refused by name.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from posekit.errors import InputError
from posekit.kinematics import Robot

from .peers import ERD

FILES = sorted(p.relative_to(ERD).as_posix() for p in ERD.rglob("*.urdf"))
EMPTY = {"ur_description/urdf/ur3.urdf"}  # an empty <robot> (a xacro leftover)
BODY = pin.FrameType.BODY


def _pin_q(model: pin.Model, names: tuple[str, ...], q: np.ndarray) -> np.ndarray:
    full = pin.neutral(model)
    for name, qi in zip(names, q, strict=True):
        joint = model.joints[model.getJointId(name)]
        if joint.nq == 2:  # continuous: (cos, sin)
            full[joint.idx_q : joint.idx_q + 2] = np.cos(qi), np.sin(qi)
        else:
            full[joint.idx_q] = qi
    return full


def _chains(path: str) -> list[tuple[str, Robot | InputError]]:
    """Up to four leaf links spread over the file, each with its chain (or the refusal)."""
    model = pin.buildModelFromUrdf(str(ERD / path))
    parents = {model.frames[f.parentFrame].name for f in model.frames if f.type == BODY}
    leaves = [  # behind at least one moving joint (not a sensor fixed to the root)
        f.name for f in model.frames if f.type == BODY and f.name not in parents and f.parentJoint
    ]
    out: list[tuple[str, Robot | InputError]] = []
    for tip in leaves[:: max(1, len(leaves) // 4)][:4]:
        try:
            out.append((tip, Robot.from_urdf(ERD / path, tip=tip)))
        except InputError as exc:
            out.append((tip, exc))
    return out


def test_every_file_is_listed():
    assert len(FILES) >= 60, FILES  # example-robot-data 4.x ships ~68 URDFs


@pytest.mark.parametrize("path", FILES)
def test_every_example_robot_data_urdf_equals_pinocchio(path):
    if path in EMPTY:
        with pytest.raises(InputError, match=r"expected <link> elements in <robot> at line 6"):
            Robot.from_urdf(ERD / path)
        return
    model = pin.buildModelFromUrdf(str(ERD / path))
    if model.nq == 0:  # no moving joint at all (the quadrotors): refused, naming the chain
        tip = model.frames[len(model.frames) - 1].name
        with pytest.raises(InputError, match=r"expected a (revolute or prismatic joint|link)"):
            Robot.from_urdf(ERD / path, tip=tip)
        return
    data = model.createData()
    rng = np.random.default_rng(len(path))
    checked = 0
    for tip, robot in _chains(path):
        if isinstance(robot, InputError):
            msg = str(robot)
            assert "mimic joints are not supported" in msg or "expected a" in msg, msg
            continue
        lo, hi = robot.qlim
        qs = np.vstack(
            [robot.random_q(rng, 4), np.where(np.isfinite(lo), lo, -3.0), np.where(np.isfinite(hi), hi, 3.0)]
        )  # fmt: skip
        fid, bid = model.getFrameId(tip, BODY), model.getFrameId(robot.root, BODY)
        for q in qs:
            full = _pin_q(model, robot.joint_names, q)
            pin.framesForwardKinematics(model, data, full)
            X = np.array(data.oMf[bid].actInv(data.oMf[fid]).homogeneous)
            np.testing.assert_allclose(robot.fk_matrix(q), X, rtol=0, atol=1e-13)
            J = np.array(pin.computeFrameJacobian(model, data, full, fid, pin.LOCAL)).reshape(6, -1)
            cols = [model.joints[model.getJointId(n)].idx_v for n in robot.joint_names]
            ours = robot.jacobian(q, frame="tool")
            np.testing.assert_allclose(ours, J[[3, 4, 5, 0, 1, 2]][:, cols], rtol=0, atol=1e-13)
        np.testing.assert_allclose(
            robot.fk_matrix(qs), [robot.fk_matrix(q) for q in qs], atol=1e-15
        )
        checked += 1
    assert checked, f"{path}: no chain checked"
