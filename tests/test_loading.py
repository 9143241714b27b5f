"""Loading anything: robust solids for open meshes checked against the closed mesh, the arm's
tip by default, packages found under other names, SRDF states, held joints."""

from __future__ import annotations

import os

import faultkin
import numpy as np
import pytest
import trimesh
from faultkin._mesh import robust_solid
from faultkin.errors import InvalidArgumentError, MeshError, URDFError
from faultkin.packages import resolve_filename
from faultkin.srdf import named_configuration
from faultkin.urdf import load_urdf, tip_candidates

ROBOTS = faultkin.models.example_robot_data_dir()
PANDA_MESHES = os.path.join(ROBOTS, "panda_description", "meshes", "collision")


def _bent_hole(mesh, near):
    """The mesh without the faces around the vertex nearest to ``near`` and their
    neighbours: on an edge or a curved part, a hole whose rim is not planar, which repair
    refuses to fill."""
    centre_vertex = int(np.argmin(np.linalg.norm(mesh.vertices - np.asarray(near), axis=1)))
    faces = set(np.flatnonzero(np.any(mesh.faces == centre_vertex, axis=1)).tolist())
    ring = np.unique(mesh.faces[list(faces)])
    faces |= set(np.flatnonzero(np.isin(mesh.faces, ring).any(axis=1)).tolist())
    opened = mesh.copy()
    opened.update_faces(~np.isin(np.arange(len(mesh.faces)), list(faces)))
    return opened


@pytest.mark.parametrize("link", ["link1", "link4", "link6", "hand"])
def test_fallback_volume_is_within_its_error_of_the_closed_mesh(link):
    closed = trimesh.load(os.path.join(PANDA_MESHES, f"{link}.stl"), force="mesh")
    assert closed.is_watertight
    exact = closed.volume
    opened = _bent_hole(closed, closed.vertices[int(np.argmax(closed.vertices[:, 2]))])
    assert not opened.is_watertight
    solid, approx = robust_solid(opened, link)
    assert approx.method in ("convex hull", "union of parts") and solid.is_watertight
    assert approx.volume == pytest.approx(solid.volume, rel=1e-9)
    # the solid holds the mesh (volume at least the exact one, less a sliver for the hole), and
    # the error estimate accounts for the excess over the closed mesh within sampling noise
    assert approx.volume >= 0.98 * exact
    assert abs(approx.volume - exact) <= 1.3 * approx.error + 0.03 * exact
    assert approx.error <= approx.volume


def test_a_convex_mesh_with_a_bent_hole_gets_its_exact_hull():
    box = trimesh.creation.box(extents=[0.3, 0.2, 0.1]).subdivide().subdivide().subdivide()
    opened = _bent_hole(box, [0.15, 0.0, 0.05])  # across an edge: the corners stay
    solid, approx = robust_solid(opened, "box")
    assert approx.method == "convex hull"
    assert approx.volume == pytest.approx(0.006, rel=1e-9)
    assert approx.error < 0.05 * approx.volume  # almost every sample lies inside


def test_separate_parts_are_united_not_hulled_together():
    a = trimesh.creation.box(extents=[0.1, 0.1, 0.1]).subdivide().subdivide().subdivide()
    b = a.copy()
    b.apply_translation([1.0, 0.0, 0.0])
    mesh = trimesh.util.concatenate([a, _bent_hole(b, [1.05, 0.0, 0.05])])
    solid, approx = robust_solid(mesh, "two boxes")
    assert approx.method == "union of parts"
    assert approx.volume == pytest.approx(0.002, rel=1e-6)  # the hull of both: 0.1 (float32)
    assert approx.error < 0.1 * approx.volume


def _write(tmp_path, body, name="r.urdf", sub=""):
    folder = tmp_path / sub if sub else tmp_path
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(f'<?xml version="1.0"?>\n<robot name="t">\n{body}\n</robot>\n')
    return str(path)


def _j(name, kind, parent, child, extra="", xyz="0 0 0.1"):
    lim = '<limit lower="-1" upper="1" effort="1" velocity="1"/>' if kind != "fixed" else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}"/><axis xyz="0 0 1"/>{lim}{extra}</joint>'
    )


def _links(*names):
    return "".join(f'<link name="{n}"/>' for n in names)


def _arm(n=3):
    body = _links("base", *(f"l{i}" for i in range(1, n + 1)))
    for i in range(1, n + 1):
        body += _j(f"j{i}", "revolute", "base" if i == 1 else f"l{i - 1}", f"l{i}")
    return body


def test_default_tip_skips_fingers_and_side_frames_and_prefers_tool_names(tmp_path):
    body = _arm(3) + _links("tool0", "ee_link", "base_frame", "finger_l", "finger_r")
    body += _j("t", "fixed", "l3", "tool0") + _j("e", "fixed", "l3", "ee_link")
    body += _j("b", "fixed", "base", "base_frame")
    body += _j("fl", "prismatic", "l3", "finger_l")
    body += _j("fr", "prismatic", "l3", "finger_r", extra='<mimic joint="fl"/>')
    path = _write(tmp_path, body)
    assert tip_candidates(path) == ["tool0", "ee_link"]
    robot = load_urdf(path, objects=())
    assert robot.n == 3 and robot.joint_names == ["j1", "j2", "j3"]
    np.testing.assert_allclose(np.asarray(robot.fkine(np.zeros(3)))[:3, 3], [0, 0, 0.4])


def test_a_gripper_joint_after_the_arm_is_held_not_taken_as_the_arms_last(tmp_path):
    # a revolute joint named for a gripper (the z1's jointGripper) before the only leaf
    body = _arm(3) + _links("mover") + _j("jointGripper", "revolute", "l3", "mover")
    path = _write(tmp_path, body)
    assert tip_candidates(path) == ["l3"]
    robot = load_urdf(path, objects=())
    assert robot.joint_names == ["j1", "j2", "j3"] and robot.link_names[-1] == "l3"
    # fingers only (prismatic joints named so, no tool frame): the arm still ends at l3
    body = _arm(3) + _links("finger_l", "finger_r")
    body += _j("finger_joint_l", "prismatic", "l3", "finger_l")
    body += _j("finger_joint_r", "prismatic", "l3", "finger_r")
    robot = load_urdf(_write(tmp_path, body, name="fingers.urdf"), objects=())
    assert robot.joint_names == ["j1", "j2", "j3"]
    # an arm that ends in a prismatic joint not named for a gripper keeps it
    body = _arm(2) + _links("slide") + _j("j3", "prismatic", "l2", "slide")
    robot = load_urdf(_write(tmp_path, body, name="slide.urdf"), objects=())
    assert robot.joint_names == ["j1", "j2", "j3"]
    # asked for, the gripper's leaf is a tip like any other
    assert load_urdf(path, tip="mover", objects=()).joint_names[-1] == "jointGripper"


def test_two_arms_are_a_tie_that_lists_the_tips(tmp_path):
    body = _links("base", "a1", "a2", "b1", "b2")
    body += _j("ja1", "revolute", "base", "a1") + _j("ja2", "revolute", "a1", "a2")
    body += _j("jb1", "revolute", "base", "b1") + _j("jb2", "revolute", "b1", "b2")
    path = _write(tmp_path, body)
    with pytest.raises(URDFError, match="--tip a2 or --tip b2"):
        load_urdf(path, objects=())
    assert load_urdf(path, tip="b2", objects=()).joint_names == ["jb1", "jb2"]
    with pytest.raises(URDFError, match="'nowhere'"):
        load_urdf(path, tip="nowhere", objects=())


def test_packages_under_other_names_and_environment_paths(tmp_path, monkeypatch):
    mesh = trimesh.creation.box(extents=[0.1, 0.1, 0.1])
    # a renamed package: the URDF sits inside it, the name in the URDF is the old one
    (tmp_path / "arm_v2" / "meshes").mkdir(parents=True)
    mesh.export(tmp_path / "arm_v2" / "meshes" / "m.stl")
    urdf = _write(tmp_path, "", sub="arm_v2/urdf")
    found = resolve_filename("package://arm_description/meshes/m.stl", urdf)
    assert found == str(tmp_path / "arm_v2" / "meshes" / "m.stl")
    # ROS 1 and ROS 2 search paths
    (tmp_path / "ws" / "src" / "gripper" / "meshes").mkdir(parents=True)
    mesh.export(tmp_path / "ws" / "src" / "gripper" / "meshes" / "g.stl")
    (tmp_path / "prefix" / "share" / "hand" / "meshes").mkdir(parents=True)
    mesh.export(tmp_path / "prefix" / "share" / "hand" / "meshes" / "h.stl")
    elsewhere = _write(tmp_path, "", sub="elsewhere")
    with pytest.raises(MeshError, match="'gripper' not found"):
        resolve_filename("package://gripper/meshes/g.stl", elsewhere)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ws" / "src"))
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path / "prefix"))
    assert resolve_filename("package://gripper/meshes/g.stl", elsewhere).endswith("g.stl")
    assert resolve_filename("package://hand/meshes/h.stl", elsewhere).endswith("h.stl")
    # example-robot-data's own index, with no package_dirs
    panda = os.path.join(ROBOTS, "panda_description", "urdf", "panda.urdf")
    robot = load_urdf(panda, objects=("collision",))
    assert all(m is not None for m in robot.link_objects("collision"))


def test_srdf_states_and_held_joints():
    panda = os.path.join(ROBOTS, "panda_description", "urdf", "panda.urdf")
    robot = faultkin.models.panda(objects=())
    q = named_configuration(robot, panda, "default")
    np.testing.assert_allclose(q, [0, -0.785398, 0, -2.35619, 0, 1.5707, 0.785398])
    with pytest.raises(InvalidArgumentError, match="its states are default"):
        named_configuration(robot, panda, "ready")
    # a held finger moves the hand's centre of mass on link 6, as the fold-in says
    held = faultkin.models.panda(objects=(), q_fixed={"panda_finger_joint1": 0.04})
    assert held.masses[6] == pytest.approx(robot.masses[6])
    assert np.allclose(held.coms[6], robot.coms[6])  # fingers open symmetrically
    assert np.abs(held.inertias[6] - robot.inertias[6]).max() > 1e-6  # the fingers moved out
    np.testing.assert_array_equal(held.inertias[:6], robot.inertias[:6])


def test_robots_built_otherwise_report_their_objects_as_given():
    robot = faultkin.models.rrc_k1207i()
    report = faultkin.object_report(robot)
    cylinders = robot.link_objects("cylinders")
    assert [r.link for r in report.records] == [k for k, m in enumerate(cylinders) if m]
    assert all(r.method == "given" and not r.approximated for r in report.records)
    per_link = report.per_link("cylinders", robot.n)
    np.testing.assert_allclose([p["volume"] for p in per_link], [m.m for m in cylinders])
    # a new robot from with_objects has no URDF records: its sets are given
    copy = robot.with_objects("extra", cylinders)
    assert {r.set for r in faultkin.object_report(copy).records} == {"cylinders", "extra"}
