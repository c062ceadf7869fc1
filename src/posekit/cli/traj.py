"""``posekit traj``: a joint or Cartesian trajectory of a named robot or a URDF chain, as CSV
or .npy."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from posekit.cli._common import numbers, precision_arg, rows, subparser
from posekit.cli.errors import UsageError
from posekit.cli.parsing import Once
from posekit.cli.poses import joint_columns
from posekit.cli.robots import ROBOTS, robot, urdf_robot
from posekit.cli.writers import CsvWriter, NpyWriter, check_output, output_file

EPILOG = f"""\
robots: {", ".join(sorted(ROBOTS))}
Joint angles are degrees unless --radians (prismatic joints of a URDF: metres); the trajectory
starts at rest and ends at rest. --urdf FILE [--tip LINK] for any URDF chain (no robot name).

examples:
  posekit traj puma560 --from 0 0 90 0 0 0 --to 20 -40 60 10 30 45 --duration 2 --rate 100
  posekit traj puma560 --from 0 0 90 0 0 0 --to 20 -40 60 10 30 45 --duration 2 --rate 100 --output q.csv
  posekit traj puma560 --from 0 0 90 0 0 0 --to 20 -40 60 10 30 45 --duration 2 --rate 50 --profile trapezoidal
  posekit traj puma560 --from 0 -40 60 10 30 45 --to 20 -60 100 -30 60 -45 --duration 1 --rate 20 --cartesian screw
columns: joint mode t, q1.., qd1.., qdd1..; --cartesian t, x,y,z,qw,qx,qy,qz, q1.. (IK along the path)
"""


def register(sub: Any) -> None:
    p = subparser(sub, "traj", "A trajectory from one configuration to another.", EPILOG)
    p.add_argument("robot", nargs="?", help=f"robot name ({', '.join(sorted(ROBOTS))})")
    p.add_argument(
        "--urdf", metavar="FILE", action=Once, help="a URDF file instead of a named robot"
    )
    p.add_argument("--tip", metavar="LINK", action=Once, help="with --urdf: the chain's last link")
    p.add_argument("--from", dest="q_from", nargs="+", required=True, action=Once, metavar="Q",
                   help="start joint angles")  # fmt: skip
    p.add_argument("--to", dest="q_to", nargs="+", required=True, action=Once, metavar="Q",
                   help="end joint angles")  # fmt: skip
    p.add_argument("--duration", required=True, action=Once, metavar="S",
                   help="seconds")  # fmt: skip
    p.add_argument("--rate", default="100", action=Once, metavar="HZ",
                   help="samples per second (default 100)")  # fmt: skip
    p.add_argument("--profile", choices=("quintic", "trapezoidal"), default="quintic", action=Once,
                   help="time scaling (default quintic)")  # fmt: skip
    p.add_argument("--cartesian", choices=("screw", "decoupled"), default=None, action=Once,
                   help="move the tool on this Cartesian path (IK along it) instead of in joint space")  # fmt: skip
    p.add_argument("--radians", action="store_true", help="angles in and out in radians")
    p.add_argument("--precision", type=precision_arg, action=Once, metavar="N|full",
                   help="decimals in CSV (default: every digit)")  # fmt: skip
    p.add_argument("--output", action=Once, metavar="FILE",
                   help="write to FILE (.csv or .npy; default: CSV on stdout)")  # fmt: skip
    p.set_defaults(run=run)


#: The most samples: the trajectory is computed in memory, ~0.5 kB a sample in joint space
#: and ~3 kB on a Cartesian path (IK along it, ~90 s per 1e6 samples), so 5 GB and 3 GB.
MOST_SAMPLES = {False: 10**7, True: 10**6}


def _times(duration: float, rate: float, cartesian: bool = False) -> np.ndarray:
    if not (np.isfinite(duration) and duration > 0 and np.isfinite(rate) and rate > 0):
        raise UsageError(f"expected --duration > 0 and --rate > 0, got {duration:g} and {rate:g}")
    steps, most = duration * rate, MOST_SAMPLES[cartesian]
    n = round(steps) + 1 if steps < most else steps + 1  # inf (past float range) stays inf
    if n < 2 or n > most:
        got = f"{n:.0f}" if math.isfinite(n) else "inf"
        where = " on a Cartesian path" if cartesian else ""
        most_text = f"1e{len(str(most)) - 1}"
        raise UsageError(
            f"expected 2 .. {most_text} samples{where}, got {got} (duration × rate + 1)"
        )
    n = int(n)
    if abs((n - 1) - duration * rate) > 1e-9 * duration * rate:  # the rate had to round
        step = duration / (n - 1)
        print(
            f"posekit: note: --duration × --rate = {duration * rate:g} is not a whole number of "
            f"steps: {n} samples {step:g} s apart ({1 / step:g} Hz), the last at --duration",
            file=sys.stderr,
        )
    return np.linspace(0.0, duration, n)


def _out_scale(args: argparse.Namespace, r: Any) -> np.ndarray:
    """``(n,)`` radians/metres -> output units: degrees for the revolute joints (unless
    --radians), metres as they are for the prismatic ones."""
    return np.where(r.revolute, 1.0 if args.radians else 180.0 / np.pi, 1.0)


def _joint(args: argparse.Namespace, r: Any, q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> Any:
    from posekit.trajectory import jtraj, trapezoidal

    tr = jtraj(q0, q1, t) if args.profile == "quintic" else trapezoidal(q0, q1, t)
    k = _out_scale(args, r)
    return np.column_stack([tr.t, tr.q * k, tr.qd * k, tr.qdd * k])


def _cartesian(
    args: argparse.Namespace, r: Any, q0: np.ndarray, q1: np.ndarray, t: np.ndarray
) -> Any:
    from posekit.kinematics.path import ik_path
    from posekit.trajectory import ctraj

    X = ctraj(r.fk(q0), r.fk(q1), t, method=args.cartesian, scaling=args.profile)
    res = ik_path(r, X, q0)
    k = _out_scale(args, r)
    if not res.success.all():
        bad = np.flatnonzero(~res.success)
        why = ", ".join(dict.fromkeys(str(r) for r in res.reason[bad]))  # in order, once each
        print(f"posekit: note: no IK solution within the limits at {len(bad)} of {len(t)} "
              f"samples: {_runs(bad)} ({why}); those rows hold NaN joint angles",
              file=sys.stderr)  # fmt: skip
    if res.jumps.size:
        print(
            f"posekit: note: the joints jump at samples {res.jumps.tolist()[:10]}", file=sys.stderr
        )
    pose = np.column_stack([X.translation, X.rotation.as_quat()])
    return np.column_stack([t, pose, res.q * k])


def _note_limits(r: Any, q: np.ndarray, flag: str, radians: bool) -> None:
    """A note on stderr naming the first joint of ``q`` (radians) outside ``r``'s limits."""
    lo, hi = r.qlim
    out = np.flatnonzero((q < lo - 1e-12) | (q > hi + 1e-12))
    if out.size == 0:
        return
    j = int(out[0])
    if not r.revolute[j]:  # a prismatic joint: metres, with or without --radians
        k, unit = 1.0, "m"
    else:
        k, unit = (1.0, "rad") if radians else (180.0 / np.pi, "deg")
    print(f"posekit: note: {flag} is outside the joint limits: q{j + 1} = {q[j] * k:.6g} is not in "
          f"[{lo[j] * k:.6g}, {hi[j] * k:.6g}] {unit}", file=sys.stderr)  # fmt: skip


def _runs(idx: np.ndarray, most: int = 5) -> str:
    """Sorted sample indices as runs, ``"11..16, 20"`` (the first ``most`` runs, then ``...``)."""
    cut = np.flatnonzero(np.diff(idx) != 1) + 1
    runs = [f"{r[0]}..{r[-1]}" if len(r) > 1 else f"{r[0]}" for r in np.split(idx, cut)]
    return ", ".join(runs[:most]) + (", ..." if len(runs) > most else "")


def _robot(args: argparse.Namespace) -> Any:
    r = urdf_robot(args.urdf, args.tip)
    if r is None:
        return robot(args.robot)
    if args.robot is not None:
        raise UsageError(f"expected a robot name or --urdf FILE, got both ({args.robot!r})")
    return r


def _check_output(out: str | None) -> None:
    """UsageError where ``--output`` names neither CSV text (``.csv``, ``.txt``) nor ``.npy``
    (any case), as the batch commands: a ``.zarr`` or ``.json`` name would hold CSV text; a
    DataError where the file cannot be written (checked before the trajectory is computed)."""
    if out in (None, "-"):
        return
    if Path(out).suffix.lower() in (".csv", ".txt", ".npy"):
        check_output(Path(out))
        return
    suffix = Path(out).suffix
    got = f"got {suffix!r}" if suffix else "got a name without a suffix"
    raise UsageError(f"--output {out}: expected .csv or .txt (CSV text) or .npy, {got}")


def run(args: argparse.Namespace) -> int:
    _check_output(args.output)  # before the work: a long trajectory must not fail after it
    npy = str(args.output).lower().endswith(".npy")
    if npy and args.precision not in (None, "full"):
        raise UsageError("--precision rounds CSV output; a .npy file holds every float64 digit")
    r = _robot(args)
    q0 = rows(numbers(args.q_from, "--from"), r.n, f"--from q1..q{r.n}")
    q1 = rows(numbers(args.q_to, "--to"), r.n, f"--to q1..q{r.n}")
    if len(q0) != 1 or len(q1) != 1:
        raise UsageError(f"expected one configuration each for --from and --to ({r.n} numbers)")
    if not args.radians:  # the revolute joints; a URDF's prismatic joints are metres
        q0, q1 = r.joint_array(q0, degrees=True), r.joint_array(q1, degrees=True)
    duration = float(numbers([args.duration], "--duration")[0])
    t = _times(duration, float(numbers([args.rate], "--rate")[0]), args.cartesian is not None)
    for flag, q in (("--from", q0[0]), ("--to", q1[0])):
        _note_limits(r, q, flag, args.radians)
    joints = joint_columns(r)
    if args.cartesian:
        data = _cartesian(args, r, q0[0], q1[0], t)
        names = ["t", "x", "y", "z", "qw", "qx", "qy", "qz", *joints]
    else:
        data = _joint(args, r, q0[0], q1[0], t)
        names = ["t", *joints, *(f"qd{j[1:]}" for j in joints), *(f"qdd{j[1:]}" for j in joints)]
    _write(args, names, data + 0.0)
    return 0


def _write(args: argparse.Namespace, names: list[str], data: np.ndarray) -> None:
    decimals = None if args.precision in (None, "full") else int(args.precision)
    out = args.output
    if out in (None, "-"):
        w = CsvWriter(sys.stdout, names, decimals)
        w.write(data)
        w.close()
        return
    binary = str(out).lower().endswith(".npy")
    with output_file(Path(out), binary) as f:
        writer: CsvWriter | NpyWriter = (
            NpyWriter(f, names) if binary else CsvWriter(f, names, decimals)
        )
        writer.write(data)
        writer.close()
    print(f"posekit: {len(data)} rows -> {out}", file=sys.stderr)
