"""Forward kinematics and the geometric Jacobian against an independent numpy DH chain and
against finite differences of fkine."""

import faultkin
import numpy as np
import pytest
from oracles import (
    Chain,
    central_jacobian,
    random_chain,
    random_q,
    random_transform,
    robot_of,
    rotx,
    rotz,
    trans,
)

CASES = [(n, conv) for n in range(1, 13) for conv in ("standard", "modified")]


@pytest.mark.parametrize(("n", "convention"), CASES)
def test_frames_fkine_jacob0_match_numpy_dh(n, convention):
    rng = np.random.default_rng(100 + 2 * n + (convention == "modified"))
    chain = random_chain(rng, n, convention, prismatic=0.4)
    chain.base = random_transform(rng)
    chain.tool = random_transform(rng, 0.2)
    robot = robot_of(chain)
    for _ in range(3):
        q = random_q(rng, chain)
        np.testing.assert_allclose(robot.frames(q), np.array(chain.frames(q)), atol=1e-12)
        np.testing.assert_allclose(robot.fkine(q), chain.fkine(q), atol=1e-12)
        np.testing.assert_allclose(robot.jacob0(q), chain.jacob0(q), atol=1e-12)


@pytest.mark.parametrize(("n", "convention"), CASES[::3])
def test_jacob0_is_the_derivative_of_fkine(n, convention):
    """Columns [v; ω]: v = ∂p/∂q_j, and [ω]× = (∂R/∂q_j) Rᵀ, both by central differences."""
    rng = np.random.default_rng(200 + n)
    chain = random_chain(rng, n, convention, prismatic=0.4)
    chain.tool = random_transform(rng, 0.3)
    robot = robot_of(chain)
    q = random_q(rng, chain)
    T = robot.fkine(q)
    dT = central_jacobian(lambda x: robot.fkine(x), q, h=1e-6)  # (4, 4, n)
    J = robot.jacob0(q)
    np.testing.assert_allclose(J[:3], dT[:3, 3, :], atol=1e-8)
    for j in range(n):
        W = dT[:3, :3, j] @ T[:3, :3].T
        np.testing.assert_allclose(W, -W.T, atol=1e-8)  # a rotation rate is skew
        np.testing.assert_allclose(J[3:, j], [W[2, 1], W[0, 2], W[1, 0]], atol=1e-8)


def test_batched_kinematics_equal_row_by_row():
    rng = np.random.default_rng(3)
    chain = random_chain(rng, 6, "standard")
    robot = robot_of(chain)
    Q = np.array([random_q(rng, chain) for _ in range(100)])  # above the parallel threshold
    F, J, FR = robot.fkine(Q), robot.jacob0(Q), robot.frames(Q)
    assert F.shape == (100, 4, 4) and J.shape == (100, 6, 6) and FR.shape == (100, 7, 4, 4)
    np.testing.assert_allclose(FR, chain.frames_batch(Q), atol=1e-12)
    for r in (0, 37, 99):
        np.testing.assert_allclose(F[r], chain.fkine(Q[r]), atol=1e-12)
        np.testing.assert_allclose(J[r], chain.jacob0(Q[r]), atol=1e-12)
        np.testing.assert_allclose(FR[r], np.array(chain.frames(Q[r])), atol=1e-12)


def test_from_placements_reproduces_a_dh_chain():
    """The generic form T_k = T_{k-1}·origins[k]·motion(q_k)·after[k] with hand-written DH
    pieces (standard DH: origin identity, after = Rz(θ) Tz(d) Tx(a) Rx(α))."""
    rng = np.random.default_rng(4)
    chain = random_chain(rng, 5, "standard", prismatic=0.0)
    origins = np.array([np.eye(4)] * 5)
    after = np.array(
        [rotz(t) @ trans(0, 0, d) @ trans(a, 0, 0) @ rotx(al) for a, d, al, t in chain.rows]
    )
    robot = faultkin.Robot.from_placements(
        "RRRRR", origins, np.tile([0, 0, 1.0], (5, 1)), after=after
    )
    for _ in range(3):
        q = random_q(rng, chain)
        np.testing.assert_allclose(robot.fkine(q), chain.fkine(q), atol=1e-12)
        np.testing.assert_allclose(robot.jacob0(q), chain.jacob0(q), atol=1e-12)


def test_from_placements_prismatic_along_a_tilted_axis():
    axis = np.array([1.0, 2.0, 2.0])  # not unit: the core normalises it
    origin = trans(0.1, 0.2, 0.3)
    robot = faultkin.Robot.from_placements("P", origin[None], axis[None])
    T = robot.fkine([0.6])
    np.testing.assert_allclose(T[:3, 3], [0.1, 0.2, 0.3] + 0.6 * axis / 3.0, atol=1e-14)
    np.testing.assert_allclose(robot.jacob0([0.6])[:, 0], np.r_[axis / 3.0, 0, 0, 0], atol=1e-14)


def test_k1207i_dh_table_and_limits():
    """EM Tables I and II (Table II prints upper before lower)."""
    robot = faultkin.models.rrc_k1207i()
    chain = Chain(
        rows=np.array(
            [
                [-0.1016, 0.0, -1.5708, 0],
                [0.1016, 0.0, 1.5708, 0],
                [-0.0857, 0.5461, -1.5708, 0],
                [0.0857, 0.0, 1.5708, 0],
                [-0.0591, 0.5461, -1.5708, 0],
                [0.0591, 0.0, 1.5708, 0],
                [0.0, 0.1778, 0.0, 0],
            ]
        ),
        types="RRRRRRR",
    )
    q = np.array([0.3, -1.0, -2.0, -1.5, 0.7, -1.0, 0.2])
    np.testing.assert_allclose(robot.fkine(q), chain.fkine(q), atol=1e-12)
    np.testing.assert_allclose(robot.qlim[0], [-3.141, -3.051, -6.28, -3.051, -6.28, -2.967, -6.28])
    np.testing.assert_allclose(robot.qlim[1], [3.141, -0.0543, 0, 0, 6.28, 0.61, 6.28])
    np.testing.assert_allclose(robot.masses, [19.051, 9.299, 11.113, 5.897, 4.536, 2.381, 0.325])
    np.testing.assert_allclose(
        robot.coms[:, 2], [-0.003, 0.3239, 0.0064, 0.32, 0.0127, 0.1219, -0.02]
    )
