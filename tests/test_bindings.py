"""Array conversion at the Python boundary."""

import faultkin
import numpy as np


def test_fortran_ordered_and_strided_arrays_read_in_index_order():
    robot = faultkin.models.rrc_k1207i()
    Q = np.random.default_rng(0).uniform(-1, 1, (6, 7))
    want = robot.fkine(Q)
    np.testing.assert_array_equal(robot.fkine(np.asfortranarray(Q)), want)
    np.testing.assert_array_equal(robot.fkine(np.ascontiguousarray(Q.T).T), want)
    wide = np.zeros((6, 14))
    wide[:, ::2] = Q
    np.testing.assert_array_equal(robot.fkine(wide[:, ::2]), want)
    np.testing.assert_array_equal(robot.fkine(Q.tolist()), want)


def test_batched_measures_read_every_layout_of_q_alike():
    # A C-contiguous float64 batch is read in place a slice at a time; every other layout is
    # converted first. Both routes must give the same bits, ô and ∇ô, over several slices.
    robot = faultkin.models.rrc_k1207i()
    objects = faultkin.ObjectSet(robot.link_objects("cylinders"))
    failure = faultkin.FreeSwinging((0.0, 0.0, -9.81))
    Q = np.random.default_rng(1).uniform(-2, 2, (3001, 7))
    want = faultkin.measures_and_gradient(robot, Q, failure, objects)
    wide = np.zeros((3001, 14))
    wide[:, ::2] = Q
    for layout in (np.asfortranarray(Q), wide[:, ::2], Q.tolist(), Q[:, :].copy()):
        got = faultkin.measures_and_gradient(robot, layout, failure, objects)
        np.testing.assert_array_equal(got[0], want[0])
        np.testing.assert_array_equal(got[1], want[1])
    np.testing.assert_array_equal(faultkin.measures(robot, Q, failure, objects), want[0])


def test_to_toml_writes_the_robot_that_an_independent_reader_sees():
    # The text is read back by tomllib (not faultkin's loader) and its DH table driven through
    # the numpy forward kinematics of tests/oracles.py: a wrong field, unit or order shows.
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib
    from oracles import Chain

    robot = faultkin.models.rrc_k1207i()
    data = tomllib.loads(robot.to_toml())
    joints = data["joints"]
    rows = np.array([[j["a"], j["d"], j["alpha"], j["theta"]] for j in joints])
    chain = Chain(
        rows=rows,
        types="".join(j["type"] for j in joints),
        convention=data["convention"],
        base=np.asarray(robot.base),
        tool=np.asarray(robot.tool),
    )
    Q = np.random.default_rng(1).uniform(-1.5, 1.5, (5, robot.n))
    for q in Q:
        np.testing.assert_allclose(chain.fkine(q), robot.fkine(q), atol=1e-12)
    qlim = np.array([[j["lower"] for j in joints], [j["upper"] for j in joints]])
    np.testing.assert_array_equal(qlim, robot.qlim)
    np.testing.assert_array_equal([j["mass"] for j in joints], robot.masses)
    assert qlim[:, 1].tolist() == [-3.051, -0.0543]  # EM Table II, joint 2 (radians)
