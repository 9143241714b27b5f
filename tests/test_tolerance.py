"""Reduced-order derivatives and local fault tolerance (PK 3.1.2, 4.1, Fig. 5)."""

from __future__ import annotations

import math

import faultkin
import numpy as np
import pytest
from faultkin import tolerance as tol
from faultkin.errors import DimensionError, InvalidArgumentError


def random_chain(rng, n):
    rows = [
        (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-math.pi, math.pi), 0.0)
        for _ in range(n)
    ]
    return faultkin.Robot.from_dh(rows, "R" * n)


def null_vector(j, rng):
    """Unit null vector of an m x (m+1) matrix, SVD-free: solve [J; r^T] x = e_last."""
    m, n = j.shape
    a = np.vstack([j, rng.normal(size=n)])
    x = np.linalg.solve(a, np.eye(n)[-1])
    return x / np.linalg.norm(x)


def test_planar_3dof_postures_fig5():
    arm = faultkin.models.planar([1.0, 1.0, 1.0])
    # Stretched out: the arm itself is singular.
    r = faultkin.local_fault_tolerance(arm, [0.0, 0.0, 0.0])
    assert r.classification == "singular" and r.sigma_full < 1e-12
    # Links 2 and 3 aligned (q3 = 0) with q2 != 0: the axes of joints 2 and 3 and the tip are
    # collinear, so the ROD without joint 1 (index 0) is singular; the arm is not.
    r = faultkin.local_fault_tolerance(arm, [0.3, 0.5, 0.0])
    assert r.classification == "internally singular"
    assert r.worst == (0,) and r.measure < 1e-12 and r.sigma_full > 0.1
    # Link 3 folded back (q3 = pi): the same ROD is singular again.
    r = faultkin.local_fault_tolerance(arm, [0.0, 1.0, math.pi])
    assert r.classification == "internally singular" and r.worst == (0,)
    # Link 3 along o0 -> o2 (q3 = -q2/2): joint 1's and joint 3's axes and the tip are
    # collinear, so the ROD without joint 2 (index 1) is singular.
    r = faultkin.local_fault_tolerance(arm, [0.0, 1.0, -0.5])
    assert r.classification == "internally singular" and r.worst == (1,)
    # A generic posture is locally fault tolerant.
    r = faultkin.local_fault_tolerance(arm, [0.3, 1.0, -1.3])
    assert r.classification == "locally fault tolerant" and r.measure > 0.1


def test_rods_delete_columns_of_jacob0():
    rng = np.random.default_rng(3)
    robot = random_chain(rng, 5)
    q = rng.uniform(-3, 3, (4, 5))
    for k in (1, 2):
        res = faultkin.rods(robot, q, k=k, task="pose")
        sets = tol.failure_sets(5, k)
        assert res.failed == sets and res.jacobians.shape == (4, len(sets), 6, 5 - k)
        for b in range(4):
            j = np.asarray(robot.jacob0(q[b]))
            for c, s in enumerate(sets):
                keep = [i for i in range(5) if i not in s]
                np.testing.assert_allclose(res.jacobians[b, c], j[:, keep], atol=1e-12)
    pos = faultkin.rods(robot, q[0], task=[0, 2])
    j = np.asarray(robot.jacob0(q[0]))
    np.testing.assert_allclose(pos.jacobians[1], j[[0, 2]][:, [0, 2, 3, 4]], atol=1e-12)


def test_sigma_and_classification_against_numpy_svd():
    rng = np.random.default_rng(4)
    robot = random_chain(rng, 6)
    q = rng.uniform(-3, 3, (20, 6))
    res = faultkin.local_fault_tolerance(robot, q, k=2, task="position")
    sets = tol.failure_sets(6, 2)
    for b in range(20):
        j = np.asarray(robot.jacob0(q[b]))[:3]
        sig = []
        for s in sets:
            keep = [i for i in range(6) if i not in s]
            sv = np.linalg.svd(j[:, keep], compute_uv=False)
            sig.append(sv.min())
            assert res.rod_manipulability[b, len(sig) - 1] == pytest.approx(np.prod(sv), rel=1e-9)
        np.testing.assert_allclose(res.sigma[b], sig, rtol=1e-9, atol=1e-12)
        assert res.measure[b] == pytest.approx(min(sig), rel=1e-9, abs=1e-12)
        assert res.worst[b] == sets[int(np.argmin(sig))]
        assert res.sigma_full[b] == pytest.approx(
            np.linalg.svd(j, compute_uv=False).min(), rel=1e-9
        )
    single = faultkin.local_fault_tolerance(robot, q[7], k=2, task="position")
    assert single.measure == pytest.approx(res.measure[7], rel=1e-12)


@pytest.mark.parametrize("case", ["planar3", "spatial4", "rrc7"])
def test_one_redundancy_relative_manipulability_is_null_component(case):
    """With n = m + 1, sqrt(det(J_-i J_-i^T)) / sqrt(det(J J^T)) = |n_i| for the unit null vector n
    (Cauchy-Binet); n is found by a linear solve, no SVD."""
    rng = np.random.default_rng(5)
    if case == "planar3":
        robot, task, rows = faultkin.models.planar([0.7, 1.1, 0.5]), "position", [0, 1]
    elif case == "spatial4":
        robot, task, rows = random_chain(rng, 4), "position", [0, 1, 2]
    else:
        robot, task, rows = faultkin.models.rrc_k1207i(), "pose", list(range(6))
    n = robot.n
    q = rng.uniform(-2.5, 2.5, (10, n))
    res = faultkin.local_fault_tolerance(robot, q, k=1, task=task)
    for b in range(10):
        j = np.asarray(robot.jacob0(q[b]))[rows]
        nv = null_vector(j, rng)
        np.testing.assert_allclose(
            res.rod_manipulability[b] / res.manipulability[b], np.abs(nv), atol=1e-8
        )


def test_bad_arguments():
    arm = faultkin.models.planar([1.0, 1.0, 1.0])
    with pytest.raises(InvalidArgumentError, match="k"):
        faultkin.local_fault_tolerance(arm, [0.1, 0.2, 0.3], k=4)
    with pytest.raises(InvalidArgumentError, match="task"):
        faultkin.rods(arm, [0.1, 0.2, 0.3], task=[0, 7])
    with pytest.raises(InvalidArgumentError, match="task"):
        faultkin.rods(arm, [0.1, 0.2, 0.3], task="orientation")
    with pytest.raises(DimensionError, match="q"):
        faultkin.rods(arm, [0.1, 0.2])
