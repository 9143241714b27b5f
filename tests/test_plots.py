"""plot_robot and its geometry helpers."""

from __future__ import annotations

import faultkin
import numpy as np
import pytest
from faultkin.plots import chain_points, equivalent_box, plot_robot


def test_chain_points_follow_the_dh_frames():
    robot = faultkin.models.rrc_k1207i()
    q = np.array([0.3, -1.0, -1.0, -1.5, 0.2, -1.0, 0.4])
    pts, apts, adirs = chain_points(robot, q)
    frames = robot.frames(q)
    # standard DH: joint k turns about z_{k-1} through o_{k-1}
    np.testing.assert_allclose(apts, frames[:-1, :3, 3], atol=1e-12)
    np.testing.assert_allclose(adirs, frames[:-1, :3, 2], atol=1e-12)
    assert pts.shape == (2 * robot.n + 2, 3)
    np.testing.assert_allclose(pts[2::2][: robot.n], frames[1:, :3, 3], atol=1e-12)
    np.testing.assert_allclose(pts[-1], robot.fkine(q)[:3, 3], atol=1e-12)


def test_equivalent_box_recovers_a_rotated_box():
    T = np.eye(4)
    c, s = np.cos(1.1), np.sin(1.1)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    c, s = np.cos(0.3), np.sin(0.3)
    Rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    T[:3, :3] = Rz @ Rx
    T[:3, 3] = [0.1, 0.2, -0.3]
    size = np.array([0.1, 0.4, 0.2])
    c, axes, half = equivalent_box(faultkin.Moments.box(size, [0.05, 0, 0]).transformed(T))
    np.testing.assert_allclose(c, T[:3, :3] @ [0.05, 0, 0] + T[:3, 3], atol=1e-12)
    np.testing.assert_allclose(np.sort(2 * half), np.sort(size), rtol=1e-10)
    # the longest axis of the box is its local y, turned by T
    longest = axes[:, np.argmax(half)]
    assert abs(longest @ T[:3, 1]) == pytest.approx(1.0, abs=1e-10)
    with pytest.raises(ValueError, match="no volume"):
        equivalent_box(faultkin.Moments.box([1, 1, 1]) * 0.0)


def test_plot_robot_draws_chain_axes_and_objects(tmp_path):
    robot = faultkin.models.rrc_k1207i()
    q = np.zeros(7)
    objs = robot.link_objects("cylinders")
    ax = plot_robot(robot, q, objects=objs, title="K-1207i", label="arm")
    n_obj = sum(m is not None for m in objs)
    assert len(ax.lines) == 1 + robot.n + 12 * n_obj
    chain = ax.lines[0]
    np.testing.assert_allclose(
        np.asarray(chain.get_data_3d()).T, chain_points(robot, q)[0], atol=1e-12
    )
    assert ax.get_title() == "K-1207i"
    ax.figure.savefig(tmp_path / "k.png")
    assert (tmp_path / "k.png").read_bytes()[:4] == b"\x89PNG"
    # drawing onto given axes, no objects
    ax2 = plot_robot(faultkin.models.planar([1, 1]), [0, 0], ax=ax, equal=False)
    assert ax2 is ax and len(ax.lines) == 1 + robot.n + 12 * n_obj + 1 + 2
    with pytest.raises(ValueError, match="expected 7 entries"):
        plot_robot(robot, q, objects=objs[:3])


def test_plot_robot_draws_point_clouds_in_link_frames():
    robot = faultkin.models.planar([1.0, 1.0])
    q = [np.pi / 2, 0.0]
    cloud = np.array([[0.0, 0.0, 0.0], [-0.5, 0.0, 0.0], [0.0, 0.0, 0.2]])  # frame 1: link end
    ax = plot_robot(robot, q, objects=[cloud, None])
    offsets = [np.asarray(c._offsets3d).T for c in ax.collections if len(c._offsets3d[0]) == 3]
    assert len(offsets) == 1
    np.testing.assert_allclose(offsets[0], [[0, 1, 0], [0, 0.5, 0], [0, 1, 0.2]], atol=1e-12)
    with pytest.raises(ValueError, match=r"\(P, 3\)"):
        plot_robot(robot, q, objects=[np.zeros((4, 2)), None])
