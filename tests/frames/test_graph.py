"""FrameGraph: the lecture's robot scene, properties over random trees, errors that explain."""

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from posekit import SE3, SO3, FrameError, FrameGraph, Points

CHAIN = ["world", "platform", "arm_base", "link1", "link2", "link3", "gripper"]


def lecture_scene(with_edges=False):
    """World <- mobile platform <- arm base <- links <- gripper; world <- camera, object, obstacle."""
    rng = np.random.default_rng(1)
    g = FrameGraph()
    edges = {}
    for a, b in itertools.pairwise(CHAIN):
        edges[a, b] = SE3.random(rng=rng, frames=(a, b))
    for other in ("camera", "object", "obstacle"):
        edges["world", other] = SE3.random(rng=rng, scale=3.0, frames=("world", other))
    for X in edges.values():
        g.add(X)
    return (g, edges) if with_edges else g


def test_object_in_gripper_frame_equals_the_hand_written_chain():
    g, edges = lecture_scene(with_edges=True)
    # the hand-written chain from the transforms as given (the lecture's T_6^0 = T_1^0 ... T_6^5)
    X_WG = SE3.identity(frames=("world", "world"))
    for a, b in itertools.pairwise(CHAIN):
        X_WG = X_WG @ edges[a, b]
    X_WO = edges["world", "object"]
    X_GO = g.get("gripper", "object")
    assert X_GO.frames == ("gripper", "object")
    assert X_GO.allclose(X_WG.inv() @ X_WO, atol=1e-12)  # X_GW @ X_WO
    np.testing.assert_allclose(
        X_GO.as_matrix(), np.linalg.inv(X_WG.as_matrix()) @ X_WO.as_matrix(), atol=1e-12
    )
    # the camera sees the object: a point of the object in camera coordinates
    p_O = Points([0.1, 0.0, 0.0], "object")
    p_C = g.get("camera", "object").apply(p_O)
    assert p_C.frame == "camera"
    expected = (
        np.linalg.inv(edges["world", "camera"].as_matrix()) @ X_WO.as_matrix() @ [0.1, 0, 0, 1]
    )
    np.testing.assert_allclose(p_C.xyz, expected[:3], atol=1e-12)


def test_path_frames_membership_and_text_view():
    g = lecture_scene()
    assert g.path("gripper", "camera") == [
        "gripper",
        "link3",
        "link2",
        "link1",
        "arm_base",
        "platform",
        "world",
        "camera",
    ]
    assert "camera" in g and "moon" not in g
    assert len(g) == 10 and set(g.frames) == set(g)
    lines = str(g).splitlines()
    assert lines[0] == "world"
    assert lines[1:4] == ["├── platform", "│   └── arm_base", "│       └── link1"]
    assert lines[-3:] == ["├── camera", "├── object", "└── obstacle"]
    assert "│                   └── gripper" in lines
    assert g.get("world", "world").allclose(SE3.identity(), atol=0)


def test_unknown_frame_suggests_close_names():
    g = lecture_scene()
    with pytest.raises(FrameError, match=r"unknown frame 'griper'; did you mean 'gripper'"):
        g.get("griper", "world")


def test_no_path_lists_the_groups():
    g = lecture_scene()
    g.add(SE3.identity(frames=("moon", "lander")))
    with pytest.raises(FrameError, match=r"no path from 'world' to 'lander'.*\{lander, moon\}"):
        g.get("world", "lander")


def test_loops_are_refused_and_duplicates_point_to_replace():
    g = lecture_scene()
    with pytest.raises(FrameError, match="would close the loop"):
        g.add(SE3.identity(frames=("camera", "gripper")))
    with pytest.raises(FrameError, match="use replace"):
        g.add(SE3.identity(frames=("platform", "world")))
    with pytest.raises(FrameError, match="unlabelled"):
        g.add(SE3.identity())
    with pytest.raises(FrameError, match="labelled X_AB but was added as X_AC"):
        g.add(SE3.identity(frames=("A", "B")), "A", "C")
    with pytest.raises(TypeError):
        g.add(SO3.identity(frames=("A", "B")))


def test_replace_moves_a_joint_and_invalidates_nothing_wrongly():
    g = lecture_scene()
    before = g.get("world", "gripper")
    g.get("world", "gripper")  # cached path
    new = SE3(SO3.rz(0.5), [0, 0, 0.1], frames=("link2", "link1"))  # given the other way round
    g.replace(new)
    after = g.get("world", "gripper")
    assert not after.allclose(before, atol=1e-6)
    expect = g.get("world", "link1") @ new.inv() @ g.get("link2", "gripper")
    assert after.allclose(expect, atol=1e-12)
    with pytest.raises(FrameError, match="no edge"):
        g.replace(SE3.identity(frames=("world", "gripper")))


def test_remove_splits_the_tree_and_clears_the_cache():
    g = lecture_scene()
    g.get("gripper", "camera")
    g.remove("world", "platform")
    with pytest.raises(FrameError, match="no path"):
        g.get("gripper", "camera")
    g.remove("world", "camera")
    assert "camera" not in g
    g.add(SE3.identity(frames=("world", "platform")))  # no loop any more
    assert g.path("object", "gripper") == ["object", "world", *CHAIN[1:]]


def test_batched_edges_broadcast():
    g = FrameGraph()
    t = np.linspace(0, 1, 5)
    g.add(
        SE3.from_translation(np.stack([t, 0 * t, 0 * t], -1), frames=("world", "robot"))
    )  # one pose per step
    g.add(SE3.from_translation([0, 1.0, 0], frames=("robot", "sensor")))
    X = g.get("world", "sensor")
    assert X.shape == (5,)
    np.testing.assert_allclose(X.translation, np.stack([t, np.ones(5), 0 * t], -1), atol=1e-15)
    assert "[batch (5,)]" in str(g)


@st.composite
def random_trees(draw):
    n = draw(st.integers(2, 9))
    parents = [draw(st.integers(0, i - 1)) for i in range(1, n)]
    flips = draw(st.lists(st.booleans(), min_size=n - 1, max_size=n - 1))
    seed = draw(st.integers(0, 2**16))
    return n, parents, flips, seed


@given(random_trees(), st.data())
def test_properties_over_random_trees(tree, data):
    n, parents, flips, seed = tree
    rng = np.random.default_rng(seed)
    g = FrameGraph()
    for child, (parent, flip) in enumerate(zip(parents, flips, strict=True), start=1):
        a, b = (f"F{parent}", f"F{child}") if not flip else (f"F{child}", f"F{parent}")
        g.add(SE3.random(rng=rng, frames=(a, b)))
    names = [f"F{i}" for i in range(n)]
    A, B, C = (data.draw(st.sampled_from(names)) for _ in range(3))
    X_AB, X_BC, X_AC = g.get(A, B), g.get(B, C), g.get(A, C)
    assert (X_AB @ X_BC).frames == X_AC.frames == (A, C)
    assert (X_AB @ X_BC).allclose(X_AC, atol=1e-12)
    assert g.get(B, A).allclose(X_AB.inv(), atol=1e-12)
    assert g.get(B, A).frames == (B, A)


def test_indexing_is_get():
    g = lecture_scene()
    assert g["gripper", "object"].allclose(g.get("gripper", "object"), atol=0)
    with pytest.raises(TypeError, match="reference"):
        g["gripper"]
