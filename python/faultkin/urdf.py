"""URDF import: a serial chain of a URDF file as a :class:`faultkin.Robot`.

The chain is the path of actuated joints (revolute, continuous, prismatic) from ``base`` to
``tip``. Without ``tip``, the tip is the leaf below ``base`` reached through the most actuated
joints, not counting gripper fingers (a leaf whose path ends in prismatic or mimic joints, or in
joints named for a gripper, finger or jaw, after the arm's last revolute joint); where every
leaf is a gripper's and its joints are named so, the tip is the link that the arm's last joint
moves, and the gripper is held at ``q_fixed`` (the Unitree z1 and the SO-ARM100 are 6- and
5-joint arms so; an arm that ends in an unnamed prismatic joint keeps it). Leaves on
the same chain (``tool0`` beside ``ee_link``) are told apart by the usual tool-frame names (tcp,
tool0, flange, end effector); a tie between chains is an error that lists them. Link frame k
of the robot (0-based, the papers' link k+1) is the URDF frame of the child link of the k-th
actuated joint on that path; frame 0 of :meth:`Robot.frames` is the base link.

- Fixed joints between two actuated joints go into the placement of the next actuated joint
  (``origins``); the links they carry fold into the moving link before them. Fixed joints after
  the last actuated joint up to ``tip`` give the tool transform.
- Every other link below ``base`` (a hand's fingers, sensors, links below ``tip``) is held rigid
  at ``q_fixed`` and folds into the nearest chain link above it, with its objects and inertials.
  Links that hang off the base before the first actuated joint move with nothing and are left out.
- Limits come from ``<limit>`` (continuous joints are unbounded); inertials (with their
  ``<origin>``) combine by mass, centre of mass and the parallel-axis theorem.
- Object sets (``robot.link_objects("collision")``, ``"visual"``, ``"hull"``): meshes (with
  ``scale``) and box/cylinder/sphere primitives of every link, moved into the link frame and
  summed exactly, at density 1 (the moments of the parts add, so parts that overlap count twice,
  as in EM eq. 22). A mesh that is not a closed surface is repaired when trimesh can close it,
  else replaced by a robust solid (its convex hull, or the union of its parts where the hull is
  far off; see ``faultkin._mesh.robust_solid``); ``"hull"`` takes the convex hull of every
  collision mesh. :func:`faultkin.object_report` lists, per link and mesh, which solid was used
  and an estimate of its volume error. Meshes are opened only for the sets asked for
  (``objects=()`` opens none: kinematics, limits and inertials need no mesh).
- A mimic joint off the chain follows its master's held value; a mimic joint on the chain, or
  one that follows a chain joint, is an error (the robot's joints are independent). Floating and
  planar joints below ``base`` are errors; so is a link with two parent joints (a closed loop).

``package://`` files are found as :mod:`faultkin.packages` describes. Errors are
:class:`faultkin.errors.URDFError` (naming the file and the joint or link) or
:class:`faultkin.errors.MeshError` (naming the mesh file: missing, unreadable, or without volume).

Example::

    >>> robot = faultkin.load_urdf("panda.urdf", tip="panda_hand_tcp")
    >>> faultkin.measures(robot, q, faultkin.Calibration(0.01), robot.link_objects("collision"))
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from . import _core
from ._mesh import closed, hull_solid, load_mesh, robust_solid
from .errors import FaultkinError, MeshError, MissingDependencyError, URDFError
from .objectreport import ObjectRecord, register
from .packages import confined_path, resolve_filename

__all__ = [
    "load_urdf",
    "link_meshes",
    "resolve_filename",
    "confined_path",
    "combine_inertials",
    "tip_candidates",
    "OBJECT_SETS",
]

OBJECT_SETS = ("collision", "visual", "hull")

_ACTUATED = {"revolute": "R", "continuous": "R", "prismatic": "P"}
_KNOWN = {"revolute", "continuous", "prismatic", "fixed", "floating", "planar"}


@dataclass
class _Parsed:
    path: str
    links: dict  # name -> yourdfpy Link
    joints: dict  # name -> yourdfpy Joint
    child_joint: dict  # child link name -> joint
    children: dict  # parent link name -> [joints]
    name: str


def _parse(path: str) -> _Parsed:
    if not os.path.isfile(path):
        raise URDFError(f"URDF file not found: {path}")
    from lxml import etree

    try:  # yourdfpy silently recovers from broken XML: check it strictly first
        root = etree.parse(path, parser=etree.XMLParser(recover=False)).getroot()
    except etree.XMLSyntaxError as exc:
        raise URDFError(f"{path}: malformed XML: {exc}") from exc
    if root.tag != "robot":
        raise URDFError(f"{path}: the root element is <{root.tag}>, not <robot>")
    etree.strip_tags(root, etree.Comment)
    _check_elements(path, root)
    if root.get("name") is None:
        root.set("name", os.path.splitext(os.path.basename(path))[0])
    import yourdfpy

    try:
        model = yourdfpy.URDF._parse_robot(xml_element=root)
    except Exception as exc:  # missing attributes, unparsable numbers, empty <geometry>
        raise URDFError(f"{path}: cannot read the URDF ({type(exc).__name__}: {exc})") from exc
    links: dict = {}
    for link in model.links:
        if link.name in links:
            raise URDFError(f"{path}: link {link.name!r} is defined twice")
        links[link.name] = link
    joints: dict = {}
    child_joint: dict = {}
    children: dict = {name: [] for name in links}
    for j in model.joints:
        if j.name in joints:
            raise URDFError(f"{path}: joint {j.name!r} is defined twice")
        if j.type not in _KNOWN:
            raise URDFError(f"{path}: joint {j.name!r} has unknown type {j.type!r}")
        for role, link in (("parent", j.parent), ("child", j.child)):
            if link not in links:
                raise URDFError(
                    f"{path}: joint {j.name!r} names {role} link {link!r}, which is not defined"
                )
        if j.child in child_joint:
            raise URDFError(
                f"{path}: closed kinematic loop: link {j.child!r} is the child of joints "
                f"{child_joint[j.child].name!r} and {j.name!r}; only trees can be imported"
            )
        joints[j.name] = j
        child_joint[j.child] = j
        children[j.parent].append(j)
    return _Parsed(path, links, joints, child_joint, children, model.name or os.path.basename(path))


def _check_elements(path: str, root) -> None:
    """Required attributes and children, checked with line numbers before yourdfpy reads them."""
    links = root.findall("link")
    if not links:
        raise URDFError(f"{path}: the robot defines no <link>")
    for el in links:
        if not el.get("name"):
            raise URDFError(f"{path}, line {el.sourceline}: <link> without a name")
    for el in root.findall("joint"):
        name = el.get("name")
        if not name:
            raise URDFError(f"{path}, line {el.sourceline}: <joint> without a name")
        if el.get("type") is None:
            raise URDFError(f"{path}, line {el.sourceline}: joint {name!r} has no type")
        for tag in ("parent", "child"):
            sub = el.find(tag)
            if sub is None or not sub.get("link"):
                raise URDFError(
                    f"{path}, line {el.sourceline}: joint {name!r} has no <{tag} link=...>"
                )


def _root(p: _Parsed) -> str:
    roots = [name for name in p.links if name not in p.child_joint]
    if len(roots) == 1:
        return roots[0]
    if not roots:
        raise URDFError(f"{p.path}: closed kinematic loop: every link has a parent joint")
    raise URDFError(f"{p.path}: several root links {roots}; pass base= to choose one")


def _subtree(p: _Parsed, base: str) -> list[str]:
    """Links below ``base`` (itself included), parents before children; detects cycles."""
    order, stack, seen = [], [base], set()
    while stack:
        link = stack.pop()
        if link in seen:
            raise URDFError(f"{p.path}: closed kinematic loop through link {link!r}")
        seen.add(link)
        order.append(link)
        stack.extend(j.child for j in reversed(p.children[link]))
    return order


def _path(p: _Parsed, base: str, tip: str) -> list:
    joints, link = [], tip
    while link != base:
        j = p.child_joint.get(link)
        if j is None:
            raise URDFError(f"{p.path}: tip link {tip!r} is not below base link {base!r}")
        joints.append(j)
        link = j.parent
    return joints[::-1]


# Usual names of an arm's tool frame, most specific first (tool0 is ROS-Industrial's).
_TOOL_NAMES = ("tcp", "tool0", "tool", "flange", "end_effector", "eef", "ee")


# Words in a joint's name that make it a gripper's, not the arm's (the Unitree z1's
# jointGripper, the SO-ARM100's gripper joint that moves its jaw).
_GRIPPER_WORDS = ("gripper", "finger", "jaw")


def _names_a_gripper(joint) -> bool:
    name = joint.name.lower()
    return any(word in name for word in _GRIPPER_WORDS)


def _arm_joints(path_joints: list) -> tuple[list, bool, bool]:
    """The actuated joints of a path that count for the arm; whether the path ends in a gripper
    finger: trailing prismatic or mimic joints, or joints named for a gripper, finger or jaw,
    after the arm's last revolute joint (fixed joints between them do not matter); and whether
    one of those is named so (a trailing prismatic joint alone may be the arm's own)."""
    cut = len(path_joints)
    finger = named = False
    while cut > 0:
        j = path_joints[cut - 1]
        moving = j.type in _ACTUATED
        gripper = moving and _names_a_gripper(j)
        if moving and j.type != "prismatic" and j.mimic is None and not gripper:
            break
        finger = finger or moving
        named = named or gripper
        cut -= 1
    return [j for j in path_joints[:cut] if j.type in _ACTUATED], finger, named


def _tool_rank(link: str) -> int:
    words = link.lower()
    return next((i for i, t in enumerate(_TOOL_NAMES) if t in words), len(_TOOL_NAMES))


def tip_candidates(path, base: str | None = None) -> list[str]:
    """The links below ``base`` that could end the arm's chain, best first: the leaves reached
    through the most actuated joints, gripper fingers not counted, and where every such leaf is
    a gripper's behind joints named for one, the link that the arm's last joint moves (see the
    module docs)."""
    p = _parse(os.fspath(path))
    base = base if base is not None else _root(p)
    if base not in p.links:
        raise URDFError(f"{p.path}: base link {base!r} is not defined")
    return _ranked_leaves(p, base, _subtree(p, base))


def _ranked_leaves(p: _Parsed, base: str, subtree: list[str]) -> list[str]:
    scored = []
    for leaf in (link for link in subtree if not p.children[link]):
        arm, finger, named = _arm_joints(_path(p, base, leaf))
        # a leaf behind joints named for a gripper stands for the link where the arm ends: the
        # chain to the leaf itself would take the gripper's joints in as the arm's last ones
        tip = arm[-1].child if named and arm else leaf
        scored.append((tip, tuple(j.name for j in arm), finger))
    if not scored:
        return []
    if any(not finger for _, _, finger in scored):
        scored = [s for s in scored if not s[2]]
    most = max(len(arm) for _, arm, _ in scored)
    best = dict.fromkeys(tip for tip, arm, _ in scored if len(arm) == most)  # in order, once
    return sorted(best, key=_tool_rank)


def _default_tip(p: _Parsed, base: str, subtree: list[str]) -> str:
    """The arm's tip (see the module docs); URDFError naming the candidates on a tie."""
    leaves = _ranked_leaves(p, base, subtree)
    if not leaves:
        raise URDFError(f"{p.path}: no link below base link {base!r}")
    chains: dict[tuple, str] = {}  # each chain's best tip
    for leaf in leaves:
        chains.setdefault(tuple(j.name for j in _arm_joints(_path(p, base, leaf))[0]), leaf)
    ranks = [_tool_rank(leaf) for leaf in leaves]
    if len(chains) == 1 and (len(leaves) == 1 or ranks[0] < ranks[1]):
        return leaves[0]
    # several chains: one tip of each (the rest of a chain's leaves end the same joints)
    offered = list(chains.values()) if len(chains) > 1 else leaves
    raise URDFError(
        f"{p.path}: several arm tips below {base!r}, each reached through "
        f"{len(next(iter(chains)))} joints: choose one with "
        + " or ".join(f"--tip {leaf}" for leaf in offered)
        + " (tip= in Python)"
    )


def _origin(j) -> np.ndarray:
    return np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float)


def _axis(p: _Parsed, j) -> np.ndarray:
    axis = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, dtype=float)
    norm = float(np.linalg.norm(axis))
    if not np.all(np.isfinite(axis)) or norm < 1e-12:
        raise URDFError(f"{p.path}: joint {j.name!r} has a zero or non-finite axis {axis.tolist()}")
    return axis / norm


def _motion(kind: str, axis: np.ndarray, value: float) -> np.ndarray:
    T = np.eye(4)
    if kind == "P":
        T[:3, 3] = axis * value
    else:  # Rodrigues
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        T[:3, :3] = np.eye(3) + np.sin(value) * K + (1 - np.cos(value)) * K @ K
    return T


def _limits(p: _Parsed, j) -> tuple[float, float]:
    if j.type == "continuous":
        return -np.inf, np.inf
    lim = j.limit
    if lim is None or lim.lower is None or lim.upper is None:
        # URDF requires <limit lower upper> on revolute and prismatic joints
        raise URDFError(
            f"{p.path}: {j.type} joint {j.name!r} has no <limit lower=... upper=...> "
            "(make it 'continuous' if it is unbounded)"
        )
    lo, hi = float(lim.lower), float(lim.upper)
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo > hi:
        raise URDFError(f"{p.path}: joint {j.name!r} has invalid limits lower={lo}, upper={hi}")
    return lo, hi


def _held_values(p: _Parsed, off_chain: list, chain_names: set, q_fixed) -> dict[str, float]:
    """Values of the off-chain moving joints (``q_fixed``, mimics resolved)."""
    if q_fixed is not None and not isinstance(q_fixed, Mapping):
        raise URDFError(f"q_fixed must map joint names to values, got {type(q_fixed).__name__}")
    q_fixed = dict(q_fixed or {})
    movable = {j.name: j for j in off_chain if j.type in _ACTUATED}
    for name in q_fixed:
        if name in chain_names:
            raise URDFError(
                f"{p.path}: q_fixed names joint {name!r}, which is on the chain (a robot joint)"
            )
        if name not in movable:
            raise URDFError(
                f"{p.path}: q_fixed names {name!r}, which is not a moving joint off the chain; "
                f"those are: {sorted(movable) or 'none'}"
            )
    values: dict[str, float] = {}
    for name, j in movable.items():
        if j.mimic is not None:
            if name in q_fixed:
                raise URDFError(
                    f"{p.path}: joint {name!r} mimics {j.mimic.joint!r}; set that one in q_fixed"
                )
            continue
        lo, hi = _limits(p, j)
        if name in q_fixed:
            v = float(q_fixed[name])
            if not (np.isfinite(v) and lo <= v <= hi):
                raise URDFError(
                    f"{p.path}: q_fixed[{name!r}] = {v} is outside the joint limits [{lo}, {hi}]"
                )
        else:  # zero, or the nearest limit when zero is outside them
            v = float(np.clip(0.0, lo, hi))
        values[name] = v
    pending = {name: j for name, j in movable.items() if j.mimic is not None}
    while pending:  # mimics of mimics resolve in dependency order
        progressed = False
        for name, j in list(pending.items()):
            master = j.mimic.joint
            if master in chain_names:
                raise URDFError(
                    f"{p.path}: mimic joint {name!r} follows chain joint {master!r}; a link that "
                    "moves with a chain joint but is not on the chain cannot be represented"
                )
            if master in pending:
                continue
            if master not in values:
                raise URDFError(
                    f"{p.path}: mimic joint {name!r} follows {master!r}, which is not a held joint"
                )
            mult = 1.0 if j.mimic.multiplier is None else float(j.mimic.multiplier)
            off = 0.0 if j.mimic.offset is None else float(j.mimic.offset)
            values[name] = mult * values[master] + off
            del pending[name]
            progressed = True
        if not progressed:
            raise URDFError(
                f"{p.path}: mimic joints {sorted(pending)} follow each other in a cycle"
            )
    return values


class _Geometry:
    """Moments of URDF geometry elements, with one record per element (see
    :class:`faultkin.objectreport.ObjectRecord`); solids are cached by file."""

    def __init__(self, p: _Parsed, package_dirs):
        self.p, self.package_dirs, self.cache = p, package_dirs, {}
        self.records: list[ObjectRecord] = []

    def moments(self, element, link: str, source: str, k: int):
        g = element.geometry
        T = np.eye(4) if element.origin is None else np.asarray(element.origin, dtype=float)
        if g is None:
            raise URDFError(f"{self.p.path}: link {link!r} has a <geometry> with no shape")
        file, method, error = None, "primitive", 0.0
        if g.box is not None:
            kind, m = "box", _core.Moments.box(np.asarray(g.box.size, dtype=float))
        elif g.cylinder is not None:
            h = float(g.cylinder.length) / 2.0
            r = float(g.cylinder.radius)
            kind, m = "cylinder", _core.Moments.cylinder((0.0, 0.0, -h), (0.0, 0.0, h), r)
        elif g.sphere is not None:
            kind, m = "sphere", _core.Moments.sphere((0.0, 0.0, 0.0), float(g.sphere.radius))
        elif g.mesh is not None:
            kind = "mesh"
            file, m, method, error = self.mesh(g.mesh, hull=source == "hull")
        else:
            raise URDFError(f"{self.p.path}: link {link!r} has a <geometry> with no known shape")
        self.records.append(
            ObjectRecord(source, k, link, kind, file, method, float(m.m), float(error))
        )
        return m.transformed(T)

    def _solid(self, path: str, hull: bool):
        key = (path, hull)
        if key not in self.cache:
            loaded, name = load_mesh(path)
            self.cache[key] = _with_repair_dependency(
                hull_solid if hull else robust_solid, loaded, name
            )
        return self.cache[key]

    def mesh(self, mesh, hull: bool = False):
        """``(path, moments, method, volume error)`` of a <mesh> element."""
        path = resolve_filename(mesh.filename, self.p.path, self.package_dirs)
        solid, approx = self._solid(path, hull)
        scale = mesh.scale
        factor = 1.0
        if scale is not None:
            s = np.broadcast_to(np.asarray(scale, dtype=float), (3,))
            if not np.all(np.isfinite(s)) or np.any(s == 0):
                raise MeshError(f"mesh {path}: invalid scale {s.tolist()}")
            if not np.allclose(s, 1.0):
                solid = solid.copy()
                solid.apply_transform(np.diag([*s, 1.0]))
                if np.prod(s) < 0:
                    solid.invert()
                factor = abs(float(np.prod(s)))
        try:
            m = _core.Moments.from_mesh(solid)
        except FaultkinError as exc:
            raise MeshError(f"mesh {path}: {exc}") from exc
        return path, m, approx.method, approx.error * factor


def _with_repair_dependency(fn, mesh, name: str):
    """``fn(mesh, name)`` with trimesh's optional repair dependency reported as
    MissingDependencyError instead of a bare ImportError."""
    try:
        return fn(mesh, name)
    except ImportError as exc:
        raise MissingDependencyError(
            f"{name} is not a closed surface, and repairing it needs {exc.name or 'networkx'}: "
            f"pip install {exc.name or 'networkx'}"
        ) from exc


def closed_mesh(mesh, name: str):
    """``faultkin._mesh.closed`` (repair of open meshes; MeshError when it stays open)."""
    return _with_repair_dependency(closed, mesh, name)


def _inertial(link) -> tuple[float, np.ndarray, np.ndarray] | None:
    """(mass, com, inertia about the com) of a URDF link in its own frame, or None."""
    it = link.inertial
    if it is None or it.mass is None:
        return None
    T = np.eye(4) if it.origin is None else np.asarray(it.origin, dtype=float)
    inertia = np.zeros((3, 3)) if it.inertia is None else np.asarray(it.inertia, dtype=float)
    R = T[:3, :3]
    return float(it.mass), T[:3, 3].copy(), R @ inertia @ R.T


def combine_inertials(parts: Sequence[tuple[float, np.ndarray, np.ndarray]]):
    """Mass, centre of mass and inertia about the combined centre of mass of rigid parts, each
    ``(mass, com (3,), inertia about its com (3, 3))`` in one frame (parallel-axis theorem)."""
    mass = float(sum(m for m, _, _ in parts))
    if mass <= 0:
        return 0.0, np.zeros(3), sum((i for _, _, i in parts), np.zeros((3, 3)))
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = np.zeros((3, 3))
    for m, c, i in parts:
        d = c - com
        inertia += i + m * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def _chain(path: str, tip, base, q_fixed):
    """Parse ``path`` and lay out the chain: placements, limits, and for every chain link the
    URDF links folded into it with their transforms into the link frame."""
    p = _parse(path)
    base = base if base is not None else _root(p)
    if base not in p.links:
        raise URDFError(f"{path}: base link {base!r} is not defined")
    subtree = _subtree(p, base)
    if tip is None:
        tip = _default_tip(p, base, subtree)
    if tip not in p.links:
        raise URDFError(f"{path}: tip link {tip!r} is not defined")
    path_joints = _path(p, base, tip)
    for j in path_joints:
        if j.type in ("floating", "planar"):
            raise URDFError(
                f"{path}: joint {j.name!r} on the chain is {j.type}; only revolute, continuous, "
                "prismatic and fixed joints are supported"
            )
        if j.mimic is not None:
            raise URDFError(
                f"{path}: joint {j.name!r} on the chain mimics {j.mimic.joint!r}; "
                "mimic joints cannot be chain joints"
            )
    actuated = [j for j in path_joints if j.type in _ACTUATED]
    if not actuated:
        raise URDFError(
            f"{path}: no revolute, continuous or prismatic joint between {base!r} and {tip!r}"
        )
    chain_names = {j.name for j in actuated}
    on_path = {j.name for j in path_joints}
    off_chain = [
        p.child_joint[link] for link in subtree[1:] if p.child_joint[link].name not in on_path
    ]
    for j in off_chain:
        if j.type in ("floating", "planar"):
            raise URDFError(
                f"{path}: joint {j.name!r} (below {base!r}) is {j.type}; it cannot be held rigid"
            )
    held = _held_values(p, off_chain, chain_names, q_fixed)

    # Placements: fixed joints accumulate into the next actuated joint's origin.
    types, origins, axes, qlim = [], [], [], []
    acc = np.eye(4)
    owner_of: dict[str, tuple[int, np.ndarray]] = {}  # link -> (chain link index, T link->owner)
    for j in path_joints:
        if j.type in _ACTUATED:
            types.append(_ACTUATED[j.type])
            origins.append(acc @ _origin(j))
            axes.append(_axis(p, j))
            qlim.append(_limits(p, j))
            acc = np.eye(4)
            owner_of[j.child] = (len(types) - 1, np.eye(4))
        else:
            acc = acc @ _origin(j)
            if types:
                owner_of[j.child] = (len(types) - 1, acc.copy())
    tool = acc
    # Every other link below base: nearest chain ancestor, through joints held at q_fixed.
    for link in subtree[1:]:
        if link in owner_of:
            continue
        j = p.child_joint[link]
        if j.parent not in owner_of:
            continue  # hangs off the base: moves with no joint
        k, T_parent = owner_of[j.parent]
        T = T_parent @ _origin(j)
        if j.type in _ACTUATED:
            T = T @ _motion(_ACTUATED[j.type], _axis(p, j), held[j.name])
        owner_of[link] = (k, T)

    n = len(types)
    members: list[list[tuple[str, np.ndarray]]] = [[] for _ in range(n)]
    for link in subtree:
        if link in owner_of:
            k, T = owner_of[link]
            members[k].append((link, T))

    return dict(
        p=p,
        base=base,
        actuated=actuated,
        types=types,
        origins=origins,
        axes=axes,
        qlim=qlim,
        tool=tool,
        members=members,
    )


def load_urdf(
    path,
    tip: str | None = None,
    base: str | None = None,
    package_dirs: Sequence[str] | None = None,
    q_fixed: Mapping[str, float] | None = None,
    objects: Sequence[str] = ("collision",),
    name: str | None = None,
):
    """Robot of the serial chain from link ``base`` (default the URDF's root) to link ``tip``
    (default the arm's tip, see the module docs) of the URDF file ``path``.

    ``package_dirs``: directories searched for ``package://`` meshes (see
    :mod:`faultkin.packages`). ``q_fixed``: ``{joint name: value}`` for the moving joints off
    the chain (default 0, or the nearest limit when 0 is outside the limits; mimic joints follow
    their master). ``objects``: the object sets to build from the link geometry, among
    ``"collision"``, ``"visual"`` and ``"hull"`` (convex hulls of the collision meshes); ``()``
    opens no mesh. Returns a :class:`faultkin.Robot` whose ``link_objects("collision")`` are
    the summed collision geometry of each link, at density 1, in link frames.

    Raises URDFError for malformed XML, closed loops, mimic/floating/planar joints where they
    cannot be represented, several arm tips without ``tip``; MeshError for missing or unreadable
    meshes (open ones get a robust solid, listed by :func:`faultkin.object_report`).
    """
    path = os.fspath(path)
    if isinstance(package_dirs, (str, os.PathLike)):
        package_dirs = [package_dirs]
    c = _chain(path, tip, base, q_fixed)
    p, base, actuated, members = c["p"], c["base"], c["actuated"], c["members"]
    types, origins, axes, qlim, tool = c["types"], c["origins"], c["axes"], c["qlim"], c["tool"]
    n = len(types)
    masses, coms, inertias = np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3, 3))
    for k in range(n):
        parts = []
        for link, T in members[k]:
            it = _inertial(p.links[link])
            if it is not None:
                m, c, inertia = it
                if not (np.isfinite(m) and m >= 0):  # combine_inertials would read it as 0
                    raise URDFError(
                        f"{path}: link {link!r} has mass {m}; a mass must be non-negative"
                    )
                R = T[:3, :3]
                parts.append((m, R @ c + T[:3, 3], R @ inertia @ R.T))
        if parts:
            masses[k], coms[k], inertias[k] = combine_inertials(parts)
        if masses[k] < 0 or not np.all(np.isfinite(inertias[k])):
            raise URDFError(
                f"{path}: link {members[k][0][0]!r} has a negative or non-finite inertial"
            )

    link_names = [base] + [j.child for j in actuated]
    try:
        robot = _core.Robot.from_placements(
            "".join(types),
            np.array(origins),
            np.array(axes),
            qlim=np.ascontiguousarray(np.array(qlim).T),
            masses=masses,
            coms=coms,
            inertias=inertias,
            name=name or p.name,
            tool=tool,
            joint_names=[j.name for j in actuated],
            link_names=link_names,
        )
    except FaultkinError as exc:
        raise URDFError(f"{path}: {exc}") from exc

    if isinstance(objects, str):
        objects = (objects,)
    geometry = _Geometry(p, package_dirs)
    for source in objects:
        if source not in OBJECT_SETS:
            raise URDFError(
                f"objects: unknown object set {source!r}; choose among "
                + ", ".join(repr(x) for x in OBJECT_SETS)
            )
        seq = []
        for k in range(n):
            parts = []
            for link, T in members[k]:
                elements = p.links[link].visuals if source == "visual" else p.links[link].collisions
                try:
                    parts.extend(
                        geometry.moments(e, link, source, k).transformed(T) for e in elements
                    )
                except MeshError as exc:
                    raise MeshError(
                        f"{exc} [{source} geometry of link {link!r}; objects=() (the command's "
                        "--objects none or inertial) imports the chain without geometry]"
                    ) from exc
            seq.append(sum(parts[1:], parts[0]) if parts else None)
        robot = robot.with_objects(source, seq)
    register(robot, geometry.records)
    return robot


def link_meshes(
    path,
    tip: str | None = None,
    base: str | None = None,
    package_dirs: Sequence[str] | None = None,
    q_fixed: Mapping[str, float] | None = None,
    source: str = "collision",
):
    """The geometry of each chain link of :func:`load_urdf`'s robot as one ``trimesh.Trimesh``
    in the link frame (meshes scaled and placed, primitives tessellated), or None for a link
    without geometry; for drawing (e.g. point clouds for :func:`faultkin.plots.plot_robot`).
    Same arguments as :func:`load_urdf`; ``source`` is "collision" or "visual"."""
    import trimesh

    if source not in ("collision", "visual"):
        raise URDFError(f"source: unknown geometry {source!r}; choose 'collision' or 'visual'")
    path = os.fspath(path)
    if isinstance(package_dirs, (str, os.PathLike)):
        package_dirs = [package_dirs]
    c = _chain(path, tip, base, q_fixed)
    p = c["p"]
    out = []
    for members in c["members"]:
        parts = []
        for link, T in members:
            elements = p.links[link].collisions if source == "collision" else p.links[link].visuals
            for e in elements:
                g = e.geometry
                if g is None:
                    continue
                if g.box is not None:
                    m = trimesh.creation.box(extents=np.asarray(g.box.size, dtype=float))
                elif g.cylinder is not None:
                    m = trimesh.creation.cylinder(
                        radius=float(g.cylinder.radius),
                        height=float(g.cylinder.length),
                        sections=24,
                    )
                elif g.sphere is not None:
                    m = trimesh.creation.icosphere(subdivisions=2, radius=float(g.sphere.radius))
                elif g.mesh is not None:
                    m, _ = load_mesh(resolve_filename(g.mesh.filename, path, package_dirs))
                    m = m.copy()
                    if g.mesh.scale is not None:
                        s = np.broadcast_to(np.asarray(g.mesh.scale, dtype=float), (3,))
                        m.apply_transform(np.diag([*s, 1.0]))
                else:
                    continue
                E = np.eye(4) if e.origin is None else np.asarray(e.origin, dtype=float)
                m.apply_transform(T @ E)
                parts.append(m)
        out.append(trimesh.util.concatenate(parts) if parts else None)
    return out
