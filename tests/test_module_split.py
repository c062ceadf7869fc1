"""Modules split by responsibility keep every name where it was: the same objects, re-exported."""

import importlib

import pytest

MOVED = [  # (old place, new place, names)
    (
        "posekit.ops.quat",
        "posekit.ops._quat_matrix",
        [
            "matrix_from_any_quat",
            "matrix_from_quat",
            "quat_from_matrix",
            "write_matrix_from_quat",
            "write_quat_from_matrix",
        ],
    ),
    (
        "posekit.geodesy.local",
        "posekit.geodesy.aer",
        ["aer_from_enu", "aer_from_ned", "enu_from_aer", "ned_from_aer"],
    ),
    ("posekit.geodesy", "posekit.geodesy.aer", ["aer_from_enu", "enu_from_aer"]),
    ("posekit.kinematics.chain", "posekit.kinematics._chain_limits", ["PRISMATIC_BOX"]),
    ("posekit.kinematics.chain", "posekit.kinematics._chain_limits", ["wrap_to_limits"]),
    ("posekit.kinematics.chain", "posekit.kinematics._chain_build", ["chain_reach"]),
    ("posekit.kinematics.chain", "posekit.kinematics._chain_fk", ["_ready"]),
    (
        "posekit.kinematics.chain",
        "posekit.kinematics._chain_jacobian",
        ["JACOBIAN_FRAMES", "MANIPULABILITY"],
    ),
]


@pytest.mark.parametrize(("old", "new", "names"), MOVED)
def test_moved_names_are_the_same_objects_at_the_old_place(old, new, names):
    a, b = importlib.import_module(old), importlib.import_module(new)
    for name in names:
        assert getattr(a, name) is getattr(b, name), f"{old}.{name} is not {new}.{name}"


def test_observer_aer_functions_stay_listed_in_local_and_geodesy():
    local, geodesy = (
        importlib.import_module(m) for m in ("posekit.geodesy.local", "posekit.geodesy")
    )
    aer = {"aer_from_ecef", "aer_from_enu", "aer_from_geodetic", "aer_from_ned", "ecef_from_aer"}
    aer |= {"enu_from_aer", "geodetic_from_aer", "ned_from_aer"}
    assert aer <= set(local.__all__) and aer <= set(geodesy.__all__)
    chain = importlib.import_module("posekit.kinematics.chain")
    assert set(chain.__all__) == {"JACOBIAN_FRAMES", "MANIPULABILITY", "Robot", "wrap_to_limits"}
