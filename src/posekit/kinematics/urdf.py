"""URDF files as serial chains: the standard library's expat parser, no network, no xacro.

Reads ``<link>`` and ``<joint>`` (``revolute``, ``continuous``, ``prismatic``, ``fixed``;
``<origin xyz rpy>``, ``<axis xyz>``, ``<limit lower upper>``); ``floating``, ``planar`` and
``<mimic>`` joints are refused. The tree of links is reduced to the chain from ``base`` to
``tip``. Each joint becomes a :class:`~posekit.kinematics.joints.Joint` with ``pre`` =
``Tl(xyz) Rz(yaw) Ry(pitch) Rx(roll)`` (URDF's fixed-axis roll-pitch-yaw) and ``post = I``; its
link frame is labelled with the child link's name. Every problem raises ``InputError`` naming
the element and its line. Visual and collision meshes are kept as paths (``robot.meshes``).
Source: the URDF XML specification, http://wiki.ros.org/urdf/XML.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any
from xml.parsers import expat

import numpy as np

from posekit.errors import InputError
from posekit.kinematics.chain import Robot
from posekit.kinematics.joints import Joint

__all__ = ["robot_from_urdf"]

_KINDS = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic",
          "fixed": "fixed"}  # fmt: skip


@dataclass
class _Element:
    tag: str
    attrs: dict[str, str]
    line: int
    children: list[_Element] = field(default_factory=list)

    def where(self) -> str:
        name = self.attrs.get("name")
        return f"<{self.tag}{f' name={name!r}' if name else ''}> at line {self.line}"

    def find(self, tag: str) -> _Element | None:
        return next((c for c in self.children if c.tag == tag), None)


def _parse(text: str | bytes) -> _Element:
    """The XML as a tree of elements with line numbers (expat: stdlib, no DTD fetching;
    bytes are decoded by expat as the XML declaration or a BOM says, UTF-8 by default)."""
    parser = expat.ParserCreate()
    stack: list[_Element] = []
    root: list[_Element] = []

    def start(tag: str, attrs: dict[str, str]) -> None:
        el = _Element(tag, attrs, parser.CurrentLineNumber)
        (stack[-1].children if stack else root).append(el)
        stack.append(el)

    def end(tag: str) -> None:
        stack.pop()

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(text, True)
    except expat.ExpatError as exc:
        raise InputError(f"expected a well-formed URDF (XML), got: {exc}") from None
    if not root or root[0].tag != "robot":
        raise InputError(f"expected a <robot> root element, got <{root[0].tag if root else ''}>")
    return root[0]


def _floats(el: _Element, key: str, default: str, count: int = 3) -> list[float]:
    raw = el.attrs.get(key, default)
    try:
        vals = [float(v) for v in raw.split()]
    except ValueError:
        vals = []
    if len(vals) != count or not all(math.isfinite(v) for v in vals):
        what = "a finite number" if count == 1 else f"{count} finite numbers"
        raise InputError(f'expected {key}="{what}" in {el.where()}, got {raw!r}')
    return vals


def _origin(el: _Element | None) -> np.ndarray:
    """``Tl(xyz) Rz(yaw) Ry(pitch) Rx(roll)`` of an ``<origin>`` (identity if absent)."""
    m = np.eye(4)
    if el is None:
        return m
    x, y, z = _floats(el, "xyz", "0 0 0")
    r, p, yaw = _floats(el, "rpy", "0 0 0")
    cr, sr, cp, sp, cy, sy = (
        math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(yaw), math.sin(yaw)
    )  # fmt: skip
    m[:3, :3] = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    m[:3, 3] = x, y, z
    return m


def _joint(el: _Element, links: set[str]) -> tuple[str, str, Joint]:
    """``(parent, child, Joint)`` of one ``<joint>`` element."""
    kind = el.attrs.get("type")
    if "name" not in el.attrs:
        raise InputError(f"expected a name on {el.where()}")
    if kind not in _KINDS:
        raise InputError(f"expected a joint type in {tuple(_KINDS)} in {el.where()}, got {kind!r}")
    ends = []
    for tag in ("parent", "child"):
        sub = el.find(tag)
        name = None if sub is None else sub.attrs.get("link")
        if name is None:
            raise InputError(f"expected <{tag} link=...> in {el.where()}")
        if name not in links:
            raise InputError(f"{el.where()} names the missing link {name!r} as its {tag}")
        ends.append(name)
    axis_el = el.find("axis")
    axis = _floats(axis_el, "xyz", "1 0 0") if axis_el is not None else [1.0, 0.0, 0.0]
    if kind != "fixed" and not any(axis):
        raise InputError(f"expected a nonzero axis in {el.where()}, got {axis}")
    qlim = None
    lim = el.find("limit")
    if kind in ("revolute", "prismatic") and lim is not None:
        lo, hi = (_floats(lim, k, "0", 1)[0] for k in ("lower", "upper"))
        if not lo <= hi:  # (both finite: _floats)
            raise InputError(f"expected lower <= upper in {lim.where()}, got {lo} > {hi}")
        qlim = (lo, hi)
    joint = Joint(
        _KINDS[kind], axis if any(axis) else (0.0, 0.0, 1.0), _origin(el.find("origin")),
        None, name=el.attrs["name"], child=ends[1], qlim=qlim,
    )  # fmt: skip
    return ends[0], ends[1], joint


def _meshes(link: _Element) -> tuple[str, ...]:
    out = []
    for part in link.children:
        geometry = part.find("geometry")
        mesh = None if geometry is None else geometry.find("mesh")
        if part.tag in ("visual", "collision") and mesh is not None and "filename" in mesh.attrs:
            out.append(mesh.attrs["filename"])
    return tuple(out)


def _read(source: Any) -> str | bytes:
    if isinstance(source, os.PathLike) or (isinstance(source, str) and "<" not in source):
        try:
            with open(source, "rb") as f:  # bytes: expat honours the declared encoding
                return f.read()
        except OSError as exc:
            msg = f"expected a URDF file or XML text, could not read {source!r}: {exc}"
            raise InputError(msg) from None
    if isinstance(source, bytes | str):
        return source
    raise InputError(f"expected a URDF path or XML text, got {type(source).__name__}")


def _check_tree(up: dict[str, tuple[str, Joint, _Element]], root: str) -> None:
    """Every link reaches ``root`` through its parents (InputError naming a loop otherwise)."""
    reached = {root}
    for start in up:
        seen: list[str] = []
        link = start
        while link not in reached:
            if link in seen:
                loop = seen[seen.index(link) :]
                raise InputError(
                    f"expected the links to form a tree, got the loop {' -> '.join(loop + [link])} "
                    f"(child -> parent; {up[link][2].where()})"
                )
            seen.append(link)
            link = up[link][0]
        reached.update(seen)


def _check_link(which: str, name: Any, names: set[str]) -> None:
    if name not in names:
        raise InputError(f"expected {which} as one of the links {sorted(names)}, got {name!r}")


def _default_tip(
    up: dict[str, tuple[str, Joint, _Element]], leaves: list[str], base: str, root: str
) -> str:
    """The single leaf link below ``base`` (``InputError`` listing them if several)."""
    below = []
    for leaf in leaves:
        link = leaf
        while link != base and link in up:
            link = up[link][0]
        if link == base and leaf != base:
            below.append(leaf)
    if not below:
        raise InputError(f"expected a link below base {base!r} (it is a leaf), got none")
    where = "" if base == root else f" below {base!r}"
    if len(below) != 1:
        raise InputError(f"expected tip=... naming one of the leaf links{where} {below}")
    return below[0]


def _walk(up: dict[str, tuple[str, Joint, _Element]], base: str, tip: str) -> list[Joint]:
    """The joints from ``base`` out to ``tip`` (``InputError``: not an ancestor, a mimic joint on
    the way, or no moving joint at all)."""
    chain: list[Joint] = []
    link = tip
    while link != base:
        if link not in up:
            raise InputError(f"link {base!r} is not an ancestor of {tip!r}")
        link, joint, el = up[link]
        if el.find("mimic") is not None:
            raise InputError(f"mimic joints are not supported ({el.where()} on the chain)")
        chain.append(joint)
    if all(j.kind == "fixed" for j in chain):
        got = (
            f"only fixed joints {[j.name for j in chain[::-1]]}" if chain else "none (base is tip)"
        )
        raise InputError(
            f"expected a revolute or prismatic joint on the chain from {base!r} to {tip!r}, "
            f"got {got}"
        )
    return chain[::-1]


def robot_from_urdf(source: Any, *, base: str | None = None, tip: str | None = None) -> Robot:
    """The serial chain from link ``base`` to link ``tip`` of a URDF.

    ``source``: a path or the XML text. ``base`` defaults to the root link, ``tip`` to the
    single leaf below ``base`` (several leaves: an ``InputError`` listing them). Limits of
    revolute and prismatic joints come from ``<limit>``; ``continuous`` joints are unbounded.
    """
    tree = _parse(_read(source))
    link_els = [c for c in tree.children if c.tag == "link"]
    if not link_els:
        raise InputError(f"expected <link> elements in {tree.where()}, got none")
    names = set()
    for el in link_els:
        if "name" not in el.attrs or el.attrs["name"] in names:
            raise InputError(f"expected a unique link name on {el.where()}")
        names.add(el.attrs["name"])
    up: dict[str, tuple[str, Joint, _Element]] = {}
    joint_names: set[str] = set()
    for el in (c for c in tree.children if c.tag == "joint"):
        parent, child, joint = _joint(el, names)
        if joint.name in joint_names:
            raise InputError(f"expected a unique joint name on {el.where()}")
        joint_names.add(joint.name)
        if child in up:
            raise InputError(f"{el.where()}: link {child!r} has two parents (a loop)")
        up[child] = (parent, joint, el)
    roots = sorted(names - set(up))
    if len(roots) != 1:
        raise InputError(f"expected one root link (a tree), got {roots or 'none (a loop)'}")
    _check_tree(up, roots[0])
    parents = {p for p, _, _ in up.values()}
    leaves = sorted(names - parents)
    base = roots[0] if base is None else base
    _check_link("base", base, names)
    tip = _default_tip(up, leaves, base, roots[0]) if tip is None else tip
    _check_link("tip", tip, names)
    chain = _walk(up, base, tip)
    robot = Robot(chain, name=tree.attrs.get("name"), root=base)
    robot.meshes = {el.attrs["name"]: _meshes(el) for el in link_els if _meshes(el)}
    return robot
