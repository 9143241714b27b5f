"""EM section V reproduced (quick settings): the results.json keys, the paper's qualitative
statements (o_1 and o_7 static, o_6 nearly so, large gains for joints 2 and 5, a small one for
joint 3, a free-swinging ratio near 10), and every reported number recomputed independently:
o_i by quadrature of EM eq. (6) over the L object (tests/oracles.py), ô_1 by the per-object sum
of eq. (22), the postures against pose (37) and the limits."""

from __future__ import annotations

import os

import faultkin
import numpy as np
import pytest
from faultkin.papers import Section
from faultkin.papers import english_maciejewski as em
from oracles import box_points


@pytest.fixture(scope="module")
def section(tmp_path_factory):
    out = tmp_path_factory.mktemp("em")
    return em.reproduce(str(out), quick=True), str(out)


def test_results_keys_and_figures(section):
    sec, out = section
    assert isinstance(sec, Section) and sec.key == "english_maciejewski"
    r = sec.results
    joints = r["single_object"]["joints"]
    assert sorted(joints) == [str(j) for j in range(1, 8)]
    for v in joints.values():
        assert {"best", "worst", "ratio", "q_best", "q_worst"} <= set(v)
        assert len(v["q_best"]) == 7 and len(v["q_worst"]) == 7
    fs = r["free_swinging"]
    assert {"best", "worst", "ratio", "q_best", "q_worst", "gravity"} <= set(fs)
    assert fs["gravity"] == [-9.81, 0.0, 0.0]
    for f in sec.figures:
        path = os.path.join(out, f)
        assert os.path.getsize(path) > 10_000
        with open(path, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"


def _l_quadrature():
    parts = [box_points(s, c, 1.0, order=6) for s, c in em.L_PARTS]
    return np.vstack([p for p, _ in parts]), np.concatenate([w for _, w in parts])


def _o_by_quadrature(robot, q, i, pts, w):
    """EM eq. (6) with the Euclidean primitive: Σ w ‖x(q + 0.1 e_i) − x(q)‖² over the points."""
    q2 = np.array(q, dtype=float)
    q2[i] += em.CALIBRATION
    F, F2 = robot.frames(q)[7], robot.frames(q2)[7]
    x, x2 = pts @ F[:3, :3].T + F[:3, 3], pts @ F2[:3, :3].T + F2[:3, 3]
    return float(w @ np.sum((x2 - x) ** 2, axis=1))


def test_single_object_numbers_are_witnessed(section):
    sec, _ = section
    robot = faultkin.models.rrc_k1207i()
    lo, hi = robot.qlim
    pts, w = _l_quadrature()
    assert float(np.sum(w)) == pytest.approx(4 * 0.06**3, rel=1e-12)
    for j, v in sec.results["single_object"]["joints"].items():
        i = int(j) - 1
        for key in ("best", "worst"):
            q = np.array(v[f"q_{key}"])
            assert np.abs(robot.fkine(q) - em.POSE_37).max() <= 1e-9
            assert np.all(q >= lo) and np.all(q <= hi)
            assert v[key] == pytest.approx(_o_by_quadrature(robot, q, i, pts, w), rel=1e-9)
        assert v["ratio"] == pytest.approx(v["worst"] / v["best"], rel=1e-12)


def test_the_papers_qualitative_statements(section):
    sec, _ = section
    joints = sec.results["single_object"]["joints"]
    ratio = {int(j): v["ratio"] for j, v in joints.items()}
    # "for static q̃_i, o_1 and o_n are static once the hand is fixed"
    assert abs(ratio[1] - 1) <= 1e-9 and abs(ratio[7] - 1) <= 1e-9
    # ... and o_1, o_7 are the same at every traced configuration, not only at the extremes
    robot = faultkin.models.rrc_k1207i()
    sm = faultkin.self_motion(robot, em.POSE_37, step=0.05, seeds=8)
    for i in (0, 6):
        cal = faultkin.Calibration(0.1)
        f = faultkin.objectives.object_measure(robot, i, 6, em.l_object(), cal)
        v = f.values(sm.points)
        assert np.ptp(v) <= 1e-9 * v.max()
    assert ratio[6] < 1.1  # "o_6 here changes very little"
    assert ratio[2] > 50 and ratio[5] > 50  # joints 2 and 5: "especially substantial"
    assert ratio[3] < 10  # joint 3: "only a factor of four"
    assert all(ratio[j] > 1.5 for j in (2, 3, 4, 5))  # "improvement is evident in all cases"


def test_free_swinging_numbers_are_witnessed(section):
    sec, _ = section
    robot = faultkin.models.rrc_k1207i()
    fs = sec.results["free_swinging"]
    objs = robot.link_objects("cylinders")
    failure = faultkin.FreeSwinging(tuple(fs["gravity"]))
    for key in ("best", "worst"):
        q = np.array(fs[f"q_{key}"])
        assert np.abs(robot.fkine(q) - em.POSE_37).max() <= 1e-9
        per_object = sum(
            float(faultkin.object_measure(robot, q, 0, k, objs[k], failure, "path"))
            for k in range(7)
            if objs[k] is not None
        )  # EM eq. (22) term by term
        assert fs[key] == pytest.approx(per_object, rel=1e-10)
    assert 5 < fs["ratio"] < 20  # the paper: 10.1 with CAD link models


def test_comparisons_name_the_papers_numbers(section):
    sec, _ = section
    papers = {c.quantity: c.paper for c in sec.comparisons}
    assert papers["V.A joint 2: worst/best o_2"] == 326.0
    assert papers["V.A joint 3: worst/best o_3"] == 4.0
    assert papers["V.B worst/best ô_1"] == 10.1
