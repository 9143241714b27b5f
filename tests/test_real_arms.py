"""Every serial arm of example-robot-data through the whole CLI with default options, its
kinematics against pinocchio (an independent reading of the same URDF), and the per-arm atlas."""

from __future__ import annotations

import json
import os

import faultkin
import numpy as np
import pytest
from faultkin.cli import app
from faultkin.defaults import reference_configuration, regular_configuration
from typer.testing import CliRunner

pin = pytest.importorskip("pinocchio")  # the `test` extra installs it; absent means not set up
runner = CliRunner()
ROBOTS = faultkin.models.example_robot_data_dir()

# (name, URDF under example-robot-data's robots/, extra robot options)
ARMS = [
    ("panda", "panda_description/urdf/panda.urdf", []),
    ("ur3", "ur_description/urdf/ur3_robot.urdf", []),
    ("ur5", "ur_description/urdf/ur5_robot.urdf", []),
    ("ur10", "ur_description/urdf/ur10_robot.urdf", []),
    ("kinova", "kinova_description/robots/kinova.urdf", []),
    ("xarm7", "xarm_description/urdf/xarm7.urdf", []),
    ("z1", "z1_description/urdf/z1.urdf", []),
    ("so100", "so_arm_description/urdf/so100.urdf", []),
    ("so101", "so_arm_description/urdf/so101.urdf", []),
    (
        "talos-left-arm",
        "talos_data/robots/talos_reduced.urdf",
        ["--base", "torso_2_link", "--tip", "arm_left_7_link"],
    ),
]
IDS = [a[0] for a in ARMS]


def _run(args):
    res = runner.invoke(app, [*args, "--json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def _options(extra):
    opts = dict(zip(extra[::2], extra[1::2], strict=True))
    return {"base": opts.get("--base"), "tip": opts.get("--tip")}


@pytest.fixture(scope="module", params=ARMS, ids=IDS)
def arm(request):
    name, rel, extra = request.param
    path = os.path.join(ROBOTS, rel)
    robot = faultkin.load_urdf(path, objects=(), **_options(extra))
    return name, path, extra, robot


def _pinocchio_pose(path, robot, q, tip=None):
    """The tool frame by pinocchio, every URDF joint off the chain at 0 (as faultkin holds
    them, all within their limits here)."""
    model = pin.buildModelFromUrdf(path)
    data = model.createData()
    x = pin.neutral(model)
    for name, value in zip(robot.joint_names, q, strict=True):
        j = model.joints[model.getJointId(name)]
        if j.nq == 2:  # continuous: (cos, sin)
            x[j.idx_q : j.idx_q + 2] = np.cos(value), np.sin(value)
        else:
            x[j.idx_q] = value
    pin.framesForwardKinematics(model, data, x)
    tip = tip or robot.link_names[-1]
    # links' frames (the SO-ARM100 has a joint named like a link: "gripper")
    T_tip = data.oMf[model.getFrameId(tip, pin.BODY)].homogeneous
    base = robot.link_names[0]
    T_base = data.oMf[model.getFrameId(base, pin.BODY)].homogeneous
    return np.linalg.inv(T_base) @ T_tip


def test_kinematics_agree_with_pinocchio(arm):
    name, path, extra, robot = arm
    rng = np.random.default_rng(3)
    lo, hi = (
        np.where(np.isfinite(v), v, s * np.pi) for v, s in zip(robot.qlim, (-1, 1), strict=True)
    )
    # the last moving link's frame, and the tool frame (fixed joints up to the tip leaf)
    tip = _options(extra)["tip"] or faultkin.urdf.tip_candidates(path)[0]
    for q in rng.uniform(lo, hi, (4, robot.n)):
        T_link = np.asarray(robot.frames(q))[-1]
        np.testing.assert_allclose(T_link, _pinocchio_pose(path, robot, q), atol=1e-9)
        T_tip = _pinocchio_pose(path, robot, q, tip)
        np.testing.assert_allclose(np.asarray(robot.fkine(q)), T_tip, atol=1e-9)


def test_every_command_runs_with_default_options(arm, tmp_path):
    name, path, extra, robot = arm
    info = _run(["info", path, *extra])
    assert info["n"] == robot.n and info["joint_names"] == robot.joint_names
    assert info["object_report"] == []  # info opens no mesh unless asked
    objects = _run(["info", path, *extra, "--objects", "collision"])
    volumes = objects["objects"]["collision"]
    assert any(v for v in volumes)
    for rec in objects["object_report"]:
        assert rec["volume"] > 0 and 0 <= rec["error"] <= rec["volume"] + 1e-12
    q = reference_configuration(robot)
    for failure, phi in (
        ("calibration:0.1", "euclidean"),
        ("free-swinging", "path"),
        ("locked", "euclidean"),
    ):
        data = _run(["measures", path, *extra, "--failure", failure, "--phi", phi])
        assert len(data["measures"]) == robot.n and np.all(np.isfinite(data["measures"]))
        assert np.all(np.asarray(data["measures"]) >= 0)
    np.testing.assert_allclose(data["q"], q)
    q_pose = regular_configuration(robot, "pose") if robot.n > 6 else q
    qs = ",".join(repr(float(v)) for v in q_pose)
    ext = _run(["extremes", path, *extra, "--q", qs, "--joint", str(robot.n - 1)])
    if ext["redundant"]:
        assert ext["best"] <= ext["worst"] + 1e-12
        for key in ("q_best", "q_worst"):
            T = np.asarray(robot.fkine(ext[key]))
            np.testing.assert_allclose(T[:3, 3], np.asarray(robot.fkine(q_pose))[:3, 3], atol=1e-6)
    else:
        assert "not redundant" in ext["note"] and ext["q"] == pytest.approx(list(q_pose))
    tol = _run(["tolerance", path, *extra])
    if tol["redundant"]:
        assert tol["measure"] >= 0 and len(tol["sigma"]) == robot.n
    else:
        assert "not redundant for this task" in tol["reason"]
    ws = _run(["ftws", path, *extra, "--plane", "xz", "--resolution", "6", "--frozen-step", "1.2"])
    assert ws["cells"] == 36 and ws["settings"]["joint_limits"] is True
    out = tmp_path / name
    res = runner.invoke(app, ["atlas", path, *extra, "--out", str(out), "--quick"])
    assert res.exit_code == 0, res.output
    atlas = json.loads((out / "atlas.json").read_text())
    assert atlas["n"] == robot.n and "calibration" in atlas["measures"]
    assert (out / "index.html").read_text().count("<img") >= 1
