"""Robot files: the examples against the built-in models, to_toml/load round trips, load by name,
and malformed files."""

from __future__ import annotations

import os

import faultkin
import numpy as np
import pytest
from faultkin.errors import InvalidArgumentError, RobotFileError
from faultkin.robotfile import load, loads_toml, to_toml

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "examples", "robots")


def _same_robot(a, b, objects_rtol=0.0):
    rng = np.random.default_rng(5)
    lo, hi = np.nan_to_num(a.qlim, posinf=1.0, neginf=-1.0)
    q = rng.uniform(lo, hi, size=(8, a.n))
    assert (a.n, a.joint_types, a.name) == (b.n, b.joint_types, b.name)
    assert a.joint_names == b.joint_names and a.link_names == b.link_names
    np.testing.assert_allclose(b.frames(q), a.frames(q), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(b.qlim, a.qlim)
    np.testing.assert_array_equal(b.masses, a.masses)
    np.testing.assert_array_equal(b.coms, a.coms)
    np.testing.assert_allclose(b.inertias, a.inertias, rtol=0, atol=1e-18)
    np.testing.assert_array_equal(b.base, a.base)
    np.testing.assert_array_equal(b.tool, a.tool)
    assert sorted(a.object_sources) == sorted(b.object_sources)
    for source in a.object_sources:
        for x, y in zip(a.link_objects(source), b.link_objects(source), strict=True):
            assert (x is None) == (y is None)
            if x is not None:
                assert y.m == pytest.approx(x.m, rel=max(objects_rtol, 1e-15))
                tol = max(objects_rtol, 1e-12)
                np.testing.assert_allclose(y.h, x.h, rtol=0, atol=tol * np.abs(x.h).max() + 1e-20)
                np.testing.assert_allclose(y.S, x.S, rtol=0, atol=tol * np.abs(x.S).max() + 1e-20)


def test_example_k1207i_is_the_builtin_model():
    # the example's cylinder end points are printed to 10 digits
    _same_robot(
        faultkin.models.rrc_k1207i(),
        load(os.path.join(EXAMPLES, "rrc-k1207i.toml")),
        objects_rtol=1e-9,
    )


def test_example_scara_reads_every_kind_of_entry():
    r = load(os.path.join(EXAMPLES, "scara-rrp.toml"))
    assert r.joint_types == "RRP" and r.joint_names == ["shoulder", "elbow", "quill"]
    assert r.link_names == ["base", "arm1", "arm2", "quill"]
    np.testing.assert_allclose(r.qlim[:, 2], [0.0, 0.2])
    # shoulder and elbow stretched out, quill 0.1 down, 0.05 m tool: (0.6, 0, 0.4 - 0.15)
    np.testing.assert_allclose(r.fkine([0, 0, 0.1])[:3, 3], [0.6, 0, 0.25], atol=1e-15)
    np.testing.assert_allclose(r.inertias[0], np.diag([0.005, 0.045, 0.045]))
    col = r.link_objects("collision")
    assert col[0].m == pytest.approx(0.35 * 0.08 * 0.06)
    assert col[1].m == pytest.approx(0.25 * 0.07 * 0.05 + np.pi * 0.04**2 * 0.1)
    payload = r.link_objects("payload")
    assert payload[:2] == [None, None]
    assert payload[2].m == pytest.approx(1000 * 4 / 3 * np.pi * 0.03**3)
    np.testing.assert_allclose(payload[2].h / payload[2].m, [0, 0, 0.05], atol=1e-15)


@pytest.mark.parametrize(
    "name", ["rrc-k1207i", "paredis-5dof", "paredis-8dof", "planar-3", "panda"]
)
def test_round_trip_of_every_builtin(name, tmp_path):
    robot = load(name)
    path = tmp_path / "robot.toml"
    path.write_text(to_toml(robot))
    _same_robot(robot, load(path))


def test_round_trip_keeps_base_tool_and_modified_dh(tmp_path):
    T = np.eye(4)
    T[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    T[:3, 3] = [0.1, -0.2, 0.3]
    robot = faultkin.Robot.from_dh(
        [[0.1, 0.2, 0.3, 0.4], [0.5, 0.0, -0.6, 0.0]],
        joint_types="RP",
        convention="modified",
        qlim=[[-1, 0], [1, 0.5]],
        masses=[1.0, 2.0],
        coms=[[0, 0, 0.1], [0.1, 0, 0]],
        name="m",
        base=T,
        tool=T,
    ).with_objects("collision", [faultkin.Moments.box([0.1, 0.2, 0.3], [0.1, 0, 0]), None])
    again = loads_toml(to_toml(robot))
    _same_robot(robot, again)
    assert again.dh[0] == "modified"


def test_load_by_name_and_file_type():
    assert load("planar-5").n == 5
    assert load("RRC_K1207i").name == faultkin.models.rrc_k1207i().name
    with pytest.raises(InvalidArgumentError, match="unknown robot 'ur5'.*rrc-k1207i"):
        load("ur5")
    with pytest.raises(RobotFileError, match="not found: nothing.toml"):
        load("nothing.toml")


@pytest.mark.parametrize(
    "text, pattern",
    [
        ("name = [", "not valid TOML"),
        ('name = "x"', "no \\[\\[joints\\]\\]"),
        ("[[joints]]\na = 1\nlenght = 2", "joints\\[0\\].*unknown keys \\['lenght'\\]"),
        ('[[joints]]\ntype = "S"', "joints\\[0\\].type"),
        ('[[joints]]\na = "one"', "joints\\[0\\].a: expected numbers"),
        ("[[joints]]\nlower = 1.0", "both lower and upper"),
        ("[[joints]]\nlower = 1.0\nupper = -1.0", "lower 1.0 exceeds upper"),
        ("[[joints]]\nmass = -1.0", "mass: must not be negative"),
        ("[[joints]]\ncom = [1, 2]", "com: expected shape \\(3,\\)"),
        ("[[joints]]\na = nan", "must be finite"),
        ('convention = "craig"\n[[joints]]', "convention"),
        ('convention = "placements"\n[[joints]]\na = 1.0', "DH keys"),
        (
            'convention = "placements"\n[[joints]]\norigin = { xyz = [0, 0, 1] }',
            "needs an axis",
        ),
        ('convention = "placements"\n[[joints]]\naxis = [0, 0, 0]', "axes\\[0\\]"),
        ("tool = [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n[[joints]]", "tool: not a rigid"),
        ('[[joints]]\n[[joints.objects]]\nshape = "cone"', "objects\\[0\\].shape"),
        ('[[joints]]\n[[joints.objects]]\nshape = "box"', "needs \\['size'\\]"),
        (
            '[[joints]]\n[[joints.objects]]\nshape = "box"\nsize = [1,1,1]\nradius = 1',
            "unknown keys",
        ),
        ('[[joints]]\n[[joints.objects]]\nshape = "mesh"\nfile = "gone.stl"', "gone.stl"),
        (
            '[[joints]]\n[[joints.objects]]\nshape = "sphere"\nradius = 1\nset = "inertial"',
            "inertial",
        ),
        ("colour = 1\n[[joints]]", "top-level keys \\['colour'\\]"),
    ],
)
def test_malformed_robot_files_raise_robot_file_errors(text, pattern, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(faultkin.errors.FaultkinError, match=pattern) as info:
        load(path)
    assert isinstance(info.value, (RobotFileError, faultkin.errors.MeshError))
    assert "bad.toml" in str(info.value) or "gone.stl" in str(info.value)


def test_mesh_objects_in_robot_files(tmp_path):
    import trimesh

    trimesh.creation.box(extents=[0.2, 0.2, 0.2]).export(tmp_path / "cube.stl")
    (tmp_path / "r.toml").write_text(
        '[[joints]]\na = 1.0\n[[joints.objects]]\nshape = "mesh"\nfile = "cube.stl"\n'
        "scale = [1.0, 2.0, 1.0]\nxyz = [0.5, 0.0, 0.0]\ndensity = 3.0\n"
    )
    m = load(tmp_path / "r.toml").link_objects("collision")[0]
    assert m.m == pytest.approx(3 * 0.2 * 0.4 * 0.2, rel=1e-6)
    np.testing.assert_allclose(m.h / m.m, [0.5, 0, 0], atol=1e-7)


def test_the_real_robots_example_runs(tmp_path):
    import subprocess
    import sys

    script = os.path.join(os.path.dirname(EXAMPLES), "real_robots.py")
    res = subprocess.run([sys.executable, script, str(tmp_path)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    robot = faultkin.models.panda()
    q = robot.qlim.mean(axis=0)
    cal = faultkin.measures(robot, q, faultkin.Calibration(0.1), robot.link_objects("collision"))
    assert f"{cal[3]:15.4e}" in res.stdout
    assert (tmp_path / "panda.png").is_file() and (tmp_path / "panda.toml").is_file()
