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


def test_to_toml_method_round_trips():
    from faultkin import robotfile

    robot = faultkin.models.rrc_k1207i()
    text = robot.to_toml()
    assert text == faultkin.to_toml(robot)
    again = robotfile.loads_toml(text)
    q = np.linspace(-0.5, 0.5, 7)
    np.testing.assert_allclose(again.fkine(q), robot.fkine(q), atol=1e-15)
    np.testing.assert_array_equal(again.qlim, robot.qlim)
