"""The robot options and new commands of the CLI, each against the Python API."""

from __future__ import annotations

import json
import os

import faultkin
import numpy as np
import pytest
from faultkin.cli import app
from faultkin.defaults import is_regular, reference_configuration, regular_configuration
from typer.testing import CliRunner

runner = CliRunner()
ROBOTS = faultkin.models.example_robot_data_dir()
UR5 = os.path.join(ROBOTS, "ur_description", "urdf", "ur5_robot.urdf")
PANDA = os.path.join(ROBOTS, "panda_description", "urdf", "panda.urdf")


def _json(args):
    res = runner.invoke(app, [*args, "--json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def _error(args) -> str:
    res = runner.invoke(app, args)
    assert res.exit_code == 2, res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    return lines[0]


def test_version():
    res = runner.invoke(app, ["--version"])
    assert res.exit_code == 0 and res.stdout.strip() == f"faultkin {faultkin.__version__}"


def test_fkine_with_numbers_and_srdf_states():
    robot = faultkin.models.panda(objects=())
    q = [0.1, -0.5, 0.2, -2.0, 0.3, 1.5, 0.4]
    data = _json(["fkine", "panda", "--q", ",".join(map(str, q))])
    np.testing.assert_allclose(data["T"], robot.fkine(q), atol=1e-15)
    state = _json(["fkine", PANDA, "--q", "default"])
    np.testing.assert_allclose(state["q"], [0, -0.785398, 0, -2.35619, 0, 1.5707, 0.785398])
    assert "its states are default" in _error(["fkine", "panda", "--q", "ready"])


def test_q_outside_the_limits_is_an_error_unless_allowed():
    line = _error(["fkine", "panda", "--q", "0,0,0,0,0,0,0"])  # joint 3's upper limit is -0.07
    assert "joint 3 (panda_joint4)" in line and "--allow-outside-limits" in line
    data = _json(["fkine", "panda", "--q", "0,0,0,0,0,0,0", "--allow-outside-limits"])
    assert data["q"] == [0.0] * 7


def test_base_tip_and_hold_on_every_command():
    talos = os.path.join(ROBOTS, "talos_data", "robots", "talos_reduced.urdf")
    # one tip offered per chain (left arm, right arm); the gripper's joint is not the arm's
    tips = "--tip gripper_left_fingertip_1_link or --tip gripper_right_fingertip_1_link"
    assert tips in _error(["info", talos])
    opts = ["--base", "torso_2_link", "--tip", "arm_left_7_link"]
    info = _json(["info", talos, *opts])
    assert info["n"] == 7 and info["joint_names"][0] == "arm_left_1_joint"
    robot = faultkin.load_urdf(talos, base="torso_2_link", tip="arm_left_7_link", objects=())
    data = _json(["fkine", talos, *opts])
    np.testing.assert_allclose(data["T"], robot.fkine(reference_configuration(robot)))
    held = _json(["info", "panda", "--hold", "panda_finger_joint1=0.04"])
    want = faultkin.models.panda(objects=(), q_fixed={"panda_finger_joint1": 0.04})
    np.testing.assert_allclose(held["masses"], want.masses)
    assert "JOINT=VALUE" in _error(["info", "panda", "--hold", "panda_finger_joint1"])
    assert "URDF files only" in _error(["info", "planar-3", "--tip", "x"])


def test_objects_mean_the_same_on_every_command():
    hull = _json(["info", PANDA, "--objects", "hull"])
    assert set(hull["objects"]) == {"hull", "inertial"}
    assert {r["method"] for r in hull["object_report"] if r["kind"] == "mesh"} == {"convex hull"}
    robot = faultkin.load_urdf(PANDA, objects=("hull",))
    q = reference_configuration(robot)
    data = _json(["measures", PANDA, "--objects", "hull"])
    want = faultkin.measures(robot, q, faultkin.Calibration(0.1), robot.link_objects("hull"))
    np.testing.assert_allclose(data["measures"], want, rtol=1e-14)
    exact = _json(["measures", PANDA])
    assert np.all(np.asarray(data["measures"]) >= np.asarray(exact["measures"]) - 1e-12)
    assert "--objects none" in _error(["measures", "panda", "--objects", "none"])


def test_tolerance_uses_a_regular_posture_and_says_when_not_redundant():
    path = os.path.join(ROBOTS, "kinova_description", "robots", "kinova.urdf")
    kinova = faultkin.load_urdf(path, objects=())
    assert not is_regular(kinova, reference_configuration(kinova))  # mid-range: stretched
    data = _json(["tolerance", path])
    q = regular_configuration(kinova)
    np.testing.assert_allclose(data["q"], q)
    J = np.asarray(kinova.jacob0(q))[:3]
    assert np.linalg.svd(J, compute_uv=False)[-1] > 1e-3  # regular, by numpy
    lft = faultkin.local_fault_tolerance(kinova, q)
    assert data["measure"] == pytest.approx(float(lft.measure), rel=1e-12)
    assert data["failed_names"][0] == ["j2s6s200_joint_1"]
    ur5 = _json(["tolerance", UR5, "--task", "pose"])  # 6 joints, one failed, 6 rows
    assert ur5["redundant"] is False and "n − k = 6 − 1 = 5" in ur5["reason"]
    none = _json(["tolerance", "paredis-5dof", "--task", "pose"])
    assert none["redundant"] is False and "not redundant for this task" in none["reason"]
    # the report's built-in robots keep their mid-range posture where it is regular
    k1207i = faultkin.models.rrc_k1207i()
    np.testing.assert_array_equal(regular_configuration(k1207i), reference_configuration(k1207i))


def test_extremes_from_a_configuration():
    q = [0.0, -1.0, -1.0, -1.5, 0.0, -1.0, 0.0]
    by_q = _json(["extremes", "rrc-k1207i", "--q", ",".join(map(str, q))])
    T = faultkin.models.rrc_k1207i().fkine(q)
    by_pose = _json(["extremes", "rrc-k1207i", "--pose", ",".join(map(str, T[:3].ravel()))])
    assert by_q["best"] == pytest.approx(by_pose["best"], rel=1e-12)
    assert "--pose" in _error(["extremes", "rrc-k1207i"])


def test_ftws_explains_an_empty_workspace_per_failed_joint(tmp_path):
    png = tmp_path / "ftws.png"
    args = ["ftws", "panda", "--plane", "xz", "--resolution", "8", "--frozen-step", "1.0"]
    res = runner.invoke(app, [*args, "--plot", str(png)])
    assert res.exit_code == 0 and res.stderr == ""  # no bar off a terminal
    assert "stays reachable when joint 3 (panda_joint4) fails" in res.stdout
    data = _json(args)
    assert data["inside"] == 0 and data["settings"]["joint_limits"] is True
    per = {p["joint"]: p["tolerant_measure"] for p in data["per_joint"]}
    assert per[3] == 0.0 and max(per.values()) > 0  # the elbow's range empties it
    assert png.read_bytes()[:4] == b"\x89PNG"
    free = _json(["ftws", "planar-4", "--resolution", "20", "--no-limits"])
    assert free["settings"]["joint_limits"] is False and "per_joint" not in free


def test_graded_command_writes_maps_and_json(tmp_path):
    out = tmp_path / "g"
    data = _json(
        [
            "graded",
            "planar-4",
            "--resolution",
            "12",
            "--frozen",
            "4",
            "--r",
            "0.9",
            "--plot",
            str(out),
        ]
    )
    g = faultkin.graded_workspace(
        faultkin.models.planar([1.0] * 4), resolution=12, frozen=4, joint_limits=False
    )
    assert data["ftws_measure"] == pytest.approx(g.measure(g.tolerant()), rel=1e-12)
    assert data["reliability"]["k1_max"] == pytest.approx(
        float(g.reliability(0.9).max()), rel=1e-12
    )
    for name in ("graded.png", "workspaces.png", "reliability.png", "graded.json"):
        assert (out / name).is_file()
    assert "--hours" in _error(["graded", "planar-4", "--rates", "0.001"])


def test_task_with_a_pose_path_from_configurations():
    assert "one of --path" in _error(["task", "planar-3"])
    line = _error(["task", "planar-3", "--path", "2,0"])
    assert "at least two waypoints" in line
    qa, qb = [0, -0.3, 0, -2, 0, 1.8, 0.8], [0.4, -0.3, 0, -2, 0, 1.8, 0.8]
    args = ["--n-alpha", "12", "--n-beta", "36", "--failures", "1"]
    data = _json(["task", "panda", "--q-path", _csv(qa), "--q-path", _csv(qb), *args])
    robot = faultkin.models.panda(objects=())
    np.testing.assert_allclose(data["path"][0], robot.fkine(qa), atol=1e-15)
    path = faultkin.Path.polyline([robot.fkine(qa), robot.fkine(qb)])
    maps = faultkin.acceptability(robot, path, n_alpha=12, n_beta=36)
    assert data["acceptable_fraction"] == pytest.approx(maps.fraction(), rel=1e-12)
    poses = [_csv(np.asarray(robot.fkine(q))[:3].ravel()) for q in (qa, qb)]
    by_pose = _json(["task", "panda", "--pose-path", poses[0], "--pose-path", poses[1], *args])
    assert by_pose["acceptable_fraction"] == pytest.approx(data["acceptable_fraction"], abs=0.02)


def _csv(values) -> str:
    return ",".join(repr(float(v)) for v in values)
