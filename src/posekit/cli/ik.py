"""``posekit ik``: the closed-form inverse kinematics, all eight branches or the nearest one;
numeric IK (:mod:`posekit.cli.ik_numeric`) for a robot without a closed form."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from posekit.cli import ik_numeric
from posekit.cli._common import (
    add_output_options,
    add_xyzw,
    check_batch,
    digits,
    numbers,
    run_batch,
    subparser,
    tolerance,
)
from posekit.cli.errors import Kernel, UsageError
from posekit.cli.grammar import is_number
from posekit.cli.output import (
    Block,
    answer,
    echo,
    emit_json,
    fmt,
    grid,
    matrix_block,
    refuse,
    render,
    units,
)
from posekit.cli.parsing import Once
from posekit.cli.poses import joint_columns, pose_aliases, pose_columns
from posekit.cli.robots import CLOSED_FORM_NAMES, ROBOTS, ClosedForm, robot, urdf_robot
from posekit.errors import InputError
from posekit.groups import SE3, SO3
from posekit.kinematics import PumaIKResult, Robot
from posekit.ops.so3 import DEFAULT_ATOL

#: Rows per batch block: the 8-branch solution holds ~6 kB a row (all branches, flags,
#: conditions), so 65,536 rows took ~430 MB (max RSS, 300k rows); 4,096 keep it near 60 MB.
IK_CHUNK_ROWS = 4_096

EPILOG = f"""\
robots: {", ".join(sorted(ROBOTS))}; --urdf FILE [--tip LINK] for any URDF chain
With a closed form ({", ".join(CLOSED_FORM_NAMES)}): all eight branches. Branch b = 4 S + 2 E + W:
shoulder r+/r-, elbow up/down, wrist noflip/flip (UR arms: the shoulder root+/root-, the signs of
sin q3 and sin q5). Other robots: numeric IK, one solution within the limits, started at
--nearest (default zeros; restarts from the seed 0 where that fails, keyed by the pose: the
same answer on every run and on any row of a file).
The target pose T_n^0 is given as --matrix (16 numbers, row-major), as --xyz with --ypr or
--quat (w x y z; x y z w with --xyzw), or as --fk Q1..Qn (the pose of those angles). Angles are
degrees unless --radians; lengths and prismatic joints metres. A pose without a solution is an
error (exit status 1).

examples:
  posekit ik puma560 --xyz 0.92 0.15 0 --ypr 0 90 0
  posekit ik puma560 --fk 20 -40 60 10 30 45
  posekit ik puma560 --fk 20 -40 60 10 30 45 --nearest 0 0 0 0 0 0
  posekit ik puma560 --matrix 1 0 0 0.43  0 1 0 0.15  0 0 1 0.49  0 0 0 1 --json
  posekit ik puma560 --input poses.csv --output joints.csv --nearest 0 -45 90 0 0 0
batch mode: columns x,y,z,qw,qx,qy,qz in (as posekit fk writes them; x,y,z,qx,qy,qz,qw with
--xyzw), q1..qn,found out: the in-limits solution nearest --nearest (default: all zeros; numeric
IK: started there), NaN and found = 0 where there is none.
"""


def register(sub: Any) -> None:
    p = subparser(sub, "ik", "Inverse kinematics: joint angles for a tool pose.", EPILOG)
    p.add_argument("robot", nargs="?", help=f"robot name ({', '.join(sorted(ROBOTS))})")
    p.add_argument(
        "--urdf", metavar="FILE", action=Once, help="a URDF file instead of a named robot"
    )
    p.add_argument("--tip", metavar="LINK", action=Once, help="with --urdf: the chain's last link")
    target = p.add_argument_group("target pose (one of --matrix, --xyz with a rotation, --fk)")
    once: dict[str, Any] = {"action": Once}
    target.add_argument(
        "--matrix", nargs="+", metavar="M", help="4x4 transform, 16 numbers row-major", **once
    )
    target.add_argument("--xyz", nargs=3, metavar=("X", "Y", "Z"), help="position [m]", **once)
    target.add_argument("--ypr", nargs=3, metavar=("YAW", "PITCH", "ROLL"), help="rotation", **once)
    target.add_argument("--quat", nargs=4, metavar="Q", help="rotation as a quaternion", **once)
    target.add_argument(
        "--fk", nargs="+", metavar="Q", help="the pose of these joint angles", **once
    )
    p.add_argument(
        "--nearest",
        nargs="+",
        metavar="Q",
        help="only the solution nearest Q1..Qn (numeric IK: the start)",
        **once,
    )
    add_xyzw(p)
    p.add_argument(
        "--atol",
        type=tolerance,
        help=f"tolerance for a --matrix rotation block, 0..0.1 (default {DEFAULT_ATOL:g})",
        **once,
    )
    add_output_options(p)
    p.set_defaults(run=run)


#: the options taking a list of numbers, which may end in the robot name written after them
_LISTS = ("matrix", "fk", "nearest")


def robot_name(args: argparse.Namespace) -> str:
    """The robot: the positional name, or (``ik --fk 0 0 0 0 0 0 puma560``) the word ending a
    list option written before it."""
    for name in _LISTS:
        values = getattr(args, name)
        if args.robot is None and values and not is_number(values[-1]):
            args.robot = values[-1]
            setattr(args, name, values[:-1])
    if args.robot is None:
        raise UsageError(f"expected a robot name ({', '.join(sorted(ROBOTS))}) or --urdf FILE")
    return str(args.robot)


def _robot(args: argparse.Namespace) -> Robot:
    """The named robot, or the chain of ``--urdf`` (then no name: ``args.robot`` is set to the
    URDF's)."""
    chain = urdf_robot(args.urdf, args.tip)
    if chain is None:
        return robot(robot_name(args))
    if args.robot is not None:
        raise UsageError(f"expected a robot name or --urdf FILE, got both ({args.robot!r})")
    args.robot = chain.name or "urdf"
    return chain


def _joints(r: Robot, tokens: list[str], what: str) -> np.ndarray:
    q = numbers(tokens, what)
    if q.size != r.n:
        raise UsageError(f"expected {what} as {r.n} numbers, got {q.size}")
    return q


def _target(args: argparse.Namespace, r: Robot, degrees: bool) -> SE3:
    given = [n for n in ("matrix", "xyz", "fk") if getattr(args, n) is not None]
    if len(given) != 1:
        raise UsageError(
            "expected one target pose: --matrix (16 numbers), --xyz with --ypr or --quat, "
            f"or --fk Q1..Q{r.n}; got {', '.join('--' + g for g in given) or 'none'}"
        )
    rotation = [n for n in ("ypr", "quat") if getattr(args, n) is not None]
    if args.atol is not None and given != ["matrix"]:
        raise UsageError("--atol is for a --matrix target")
    if given != ["xyz"] and rotation:
        raise UsageError(f"--{rotation[0]} goes with --xyz")
    if args.matrix is not None:
        m = numbers(args.matrix, "--matrix")
        if m.size != 16:
            raise UsageError(f"expected --matrix as 16 numbers (4x4, row-major), got {m.size}")
        atol = DEFAULT_ATOL if args.atol is None else args.atol
        return SE3.from_matrix(m.reshape(4, 4), atol=atol)
    if args.fk is not None:
        return r.fk(_joints(r, args.fk, "--fk joint angles"), degrees=degrees)
    if len(rotation) > 1:
        raise UsageError("give one of --ypr or --quat for the rotation, not both")
    if not rotation:
        raise UsageError("--xyz needs the rotation as --ypr YAW PITCH ROLL or --quat W X Y Z")
    if args.ypr is not None:
        R = SO3.from_ypr(numbers(args.ypr, "--ypr"), degrees=degrees)
    else:
        q = numbers(args.quat, "--quat")
        R = SO3.from_xyzw(q) if args.xyzw else SO3.from_quat(q)
    return SE3(R, numbers(args.xyz, "--xyz"))


def unreachable(sol: PumaIKResult) -> InputError:
    """The error for a pose without solutions, with the reason the library reports (NaN and
    inf are refused before ik runs, so ``not_finite`` does not come here)."""
    return InputError(
        f"target pose unreachable ({sol.reason}): the wrist centre lies "
        f"{float(sol.distance):.6g} m outside the workspace"
    )


def make_kernel(r: ClosedForm, q_ref: np.ndarray, *, degrees: bool, xyzw: bool) -> Kernel:
    """``(n, 7)`` pose rows -> ``(n, robot.n + 1)``: the nearest in-limits solution, found."""

    def kernel(a: np.ndarray) -> np.ndarray:
        R = SO3.from_xyzw(a[:, 3:]) if xyzw else SO3.from_quat(a[:, 3:])
        sol = r.ik(SE3(R, a[:, :3]), q_ref=q_ref, degrees=degrees)
        q, found = sol.nearest(q_ref, degrees=degrees)
        return np.concatenate([q, np.reshape(found, (-1, 1)).astype(np.float64)], axis=-1)

    return kernel


def _branch_table(sol: PumaIKResult, q: np.ndarray, precision: str) -> str:
    head = ["b", "shoulder", "elbow", "wrist"] + [f"q{j + 1}" for j in range(q.shape[-1])]
    cells = []
    for b, label in enumerate(sol.branches):
        flags = ["ok" if sol.within_limits[b] else "OUT", "yes" if sol.singular_wrist[b] else "-"]
        cells.append([str(b), *label.split(), *(fmt(v, precision) for v in q[b]), *flags])
    return grid(cells, head + ["limits", "wrist singular"])


def _branches_block(sol: PumaIKResult, q: np.ndarray, r: ClosedForm) -> Block:
    """All eight branches as one block, a row per branch ``b``, with its per-row facts."""
    labels = [label.split() for label in sol.branches]
    extra = {
        "shoulder": [s for s, _, _ in labels], "elbow": [e for _, e, _ in labels],
        "wrist": [w for _, _, w in labels], "within_limits": sol.within_limits,
        "singular_wrist": sol.singular_wrist, "cond_wrist": sol.cond_wrist,
    }  # fmt: skip
    return Block("branches", "all eight branches", joint_columns(r), q, extra=extra)


def _print_text(
    args: argparse.Namespace, target: Block, sol: PumaIKResult, nearest: Block | None
) -> None:
    """The text answer: the target, the reachability, then the nearest or all branches."""
    p = digits(args)
    print(render([target], p))
    yes_no = {n: "yes" if getattr(sol, f"singular_{n}") else "no" for n in ("shoulder", "elbow")}
    print(
        f"reachable, margin to the workspace boundary {fmt(-float(sol.distance), p)}"
        f" m; singular: shoulder {yes_no['shoulder']}, elbow {yes_no['elbow']}"
    )
    if nearest is not None:
        print(render([nearest], p))
        return
    print(f"all eight branches [{units(args)}]:")
    print(_branch_table(sol, np.degrees(sol.q) if not args.radians else sol.q, p))
    if sol.reason:
        print(f"no branch within the joint limits ({sol.reason})")


def run(args: argparse.Namespace) -> int:
    r = _robot(args)
    degrees = not args.radians
    ref = None if args.nearest is None else _joints(r, args.nearest, "--nearest joint angles")
    targets = [a for a in ("matrix", "xyz", "ypr", "quat", "fk") if getattr(args, a)]
    if check_batch(args, targets, single_only=("atol",)):
        if isinstance(r, ClosedForm):  # the nearest branch: to --nearest, default zeros
            q_ref = np.zeros(r.n) if ref is None else ref
            kernel = make_kernel(r, q_ref, degrees=degrees, xyzw=args.xyzw)
        else:  # as the single command: started at --nearest (zeros), pulled toward it if given
            kernel = ik_numeric.make_kernel(r, ref, degrees=degrees, xyzw=args.xyzw)
        return run_batch(
            args, kernel, pose_columns(args.xyzw), [*joint_columns(r), "found"],
            aliases=pose_aliases(args.xyzw), chunk_rows=IK_CHUNK_ROWS,
        )  # fmt: skip
    X = _target(args, r, degrees)
    if not isinstance(r, ClosedForm):
        return ik_numeric.run(args, r, X, ref)
    sol = r.ik(X, q_ref=ref, degrees=degrees)
    target = matrix_block("matrix", "target T_6^0", X.reshape(1))
    head: dict[str, Any] = {
        "robot": args.robot.lower(), "reachable": sol.reachable, "reason": sol.reason,
        "distance": sol.distance, "singular_shoulder": sol.singular_shoulder,
        "singular_elbow": sol.singular_elbow, "q_ref": ref,
    }  # fmt: skip
    if not sol.reachable:
        return refuse(args, answer(args, "ik", target, [], **head), str(unreachable(sol)))
    q = np.degrees(sol.q) if degrees else sol.q
    to = [_branches_block(sol, q, r)]
    if ref is not None:
        q_near, found = sol.nearest(ref, degrees=degrees)
        if not found:
            reason = sol.reason or "no_branch_within_limits"
            message = f"no solution within the joint limits ({reason})"
            return refuse(args, answer(args, "ik", target, [], **head), message)
        label = f"nearest to q_ref = ({echo(ref)}) [{units(args)}]"
        to = [Block("nearest", label, joint_columns(r), q_near.reshape(1, -1))]
    if args.json:
        emit_json(answer(args, "ik", target, to, **head))
    else:
        _print_text(args, target, sol, to[0] if ref is not None else None)
    return 0
