"""Moments (EM eqs. 8-13): exact primitives against quadrature and the mesh route, and their
algebra (add, scale, transform, I = tr(S)·1 − S) against brute force on point clouds."""

import faultkin
import numpy as np
import pytest
import trimesh
from faultkin import Moments
from oracles import (
    box_points,
    cloud_moments,
    cylinder_points,
    random_rotation,
    random_transform,
    sphere_points,
)


def assert_moments(M, m, h, S, rtol=1e-10):
    scale = abs(m) + np.abs(S).max()
    np.testing.assert_allclose(M.m, m, rtol=rtol, atol=0)
    np.testing.assert_allclose(M.h, h, atol=rtol * scale)
    np.testing.assert_allclose(M.S, S, atol=rtol * scale)


def test_box_against_quadrature():
    size, center = np.array([0.3, 0.1, 0.7]), np.array([0.2, -0.4, 0.05])
    m, h, S, I = cloud_moments(*box_points(size, center, density=2.5))
    M = Moments.box(size, center=center, density=2.5)
    assert_moments(M, m, h, S)
    np.testing.assert_allclose(M.I, I, atol=1e-12)
    np.testing.assert_allclose(M.centroid, center, atol=1e-14)


def test_cylinder_and_sphere_against_quadrature():
    p0, p1 = np.array([0.1, 0.2, -0.3]), np.array([-0.2, 0.5, 0.4])
    assert_moments(
        Moments.cylinder(p0, p1, 0.07, density=3.0),
        *cloud_moments(*cylinder_points(p0, p1, 0.07, 3.0))[:3],
    )
    c = np.array([0.3, -0.1, 0.2])
    assert_moments(
        Moments.sphere(c, 0.25, density=0.5), *cloud_moments(*sphere_points(c, 0.25, 0.5))[:3]
    )


def test_box_and_sphere_against_the_mesh_route():
    T = random_transform(np.random.default_rng(1), 0.5)
    size = np.array([0.4, 0.2, 0.3])
    M = Moments.box(size).transformed(T)
    assert_moments(
        Moments.from_mesh(trimesh.creation.box(extents=size, transform=T)), M.m, M.h, M.S
    )
    # an icosphere is inscribed: its moments approach the ball's from below as it refines
    ball = Moments.sphere((0.1, 0.2, 0.3), 0.5)
    errors = []
    for sub in (1, 2, 3, 4, 5):
        mesh = trimesh.creation.icosphere(subdivisions=sub, radius=0.5)
        mesh.apply_translation((0.1, 0.2, 0.3))
        Mm = Moments.from_mesh(mesh)
        errors.append(abs(Mm.m - ball.m) / ball.m)
        np.testing.assert_allclose(Mm.centroid, (0.1, 0.2, 0.3), atol=1e-12)
    assert all(b < a / 3.5 for a, b in zip(errors, errors[1:], strict=False)), errors
    assert errors[-1] < 1e-3


def test_tessellated_cylinder_converges_to_the_exact_one():
    """A prism with s sections inscribed in the cylinder: volume error ~ (2π/s)²/6, and the
    second moments converge alike."""
    T = random_transform(np.random.default_rng(2), 0.3)
    radius, height = 0.1, 0.6
    p0 = T[:3, :3] @ [0, 0, -height / 2] + T[:3, 3]
    p1 = T[:3, :3] @ [0, 0, height / 2] + T[:3, 3]
    exact = Moments.cylinder(p0, p1, radius)
    rel = []
    for sections in (8, 16, 32, 64, 128):
        mesh = trimesh.creation.cylinder(
            radius=radius, height=height, sections=sections, transform=T
        )
        M = Moments.from_mesh(mesh)
        vol_err = abs(M.m - exact.m) / exact.m
        S_err = np.abs(M.S - exact.S).max() / np.abs(exact.S).max()
        expected = 1 - np.sin(2 * np.pi / sections) * sections / (2 * np.pi)  # polygon area deficit
        np.testing.assert_allclose(vol_err, expected, rtol=1e-6)
        rel.append(max(vol_err, S_err))
        np.testing.assert_allclose(M.h / M.m, (p0 + p1) / 2, atol=1e-12)
    assert all(b < a / 3.5 for a, b in zip(rel, rel[1:], strict=False)), rel
    assert rel[-1] < 1e-3


def test_mesh_file_route(tmp_path):
    size = np.array([0.2, 0.3, 0.5])
    path = tmp_path / "box.stl"
    trimesh.creation.box(extents=size).export(path)
    M = Moments.from_mesh(str(path), density=2.0)
    ref = Moments.box(size, density=2.0)
    assert_moments(M, ref.m, ref.h, ref.S, rtol=1e-6)


def test_algebra_against_point_clouds():
    rng = np.random.default_rng(5)
    pts_a, w_a = rng.normal(size=(40, 3)), rng.uniform(0.1, 2.0, 40)
    pts_b, w_b = rng.normal(size=(25, 3)) + 1.0, rng.uniform(0.1, 2.0, 25)

    def cloud(pts, w):
        return sum(Moments.point(wk, p) for wk, p in zip(w, pts, strict=True))

    A, B = cloud(pts_a, w_a), cloud(pts_b, w_b)
    m, h, S, I = cloud_moments(pts_a, w_a)
    assert_moments(A, m, h, S)
    np.testing.assert_allclose(A.I, I, rtol=1e-12)  # EM eq. 10: ∫ρ RᵀR
    np.testing.assert_allclose(A.I, np.trace(A.S) * np.eye(3) - A.S, rtol=1e-12)
    # union of disjoint parts
    assert_moments(A + B, *cloud_moments(np.vstack([pts_a, pts_b]), np.r_[w_a, w_b])[:3])
    # scaling the weighting (EM eqs. 11-13)
    assert_moments(2.5 * A, *cloud_moments(pts_a, 2.5 * w_a)[:3])
    assert_moments(
        A * 0.3 + B * 1.7,
        *cloud_moments(np.vstack([pts_a, pts_b]), np.r_[0.3 * w_a, 1.7 * w_b])[:3],
    )
    # rigid transform: the moments of the moved points
    for _ in range(3):
        T = random_transform(rng, 2.0)
        pts_t = pts_a @ T[:3, :3].T + T[:3, 3]
        assert_moments(A.transformed(T), *cloud_moments(pts_t, w_a)[:3])
        # composing transforms
        T2 = random_transform(rng, 1.0)
        assert_moments(
            A.transformed(T).transformed(T2),
            *cloud_moments(pts_t @ T2[:3, :3].T + T2[:3, 3], w_a)[:3],
        )


def test_from_inertial_is_a_mass_density():
    """A uniform box of mass M: its inertia about the centroid is M(b² + c²)/12, ... ."""
    size, com, mass = np.array([0.2, 0.5, 0.3]), np.array([0.1, 0.0, -0.2]), 7.0
    R = random_rotation(np.random.default_rng(6))
    a, b, c = size
    J = mass / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, com
    ref = Moments.box(size, density=mass / np.prod(size)).transformed(T)
    M = Moments.from_inertial(mass, com, R @ J @ R.T)
    assert_moments(M, ref.m, ref.h, ref.S)
    assert_moments(
        Moments.from_inertial(mass, com, R @ J @ R.T, density=3.0), 3 * ref.m, 3 * ref.h, 3 * ref.S
    )
    point = Moments.from_inertial(2.0, com)
    assert_moments(point, 2.0, 2.0 * com, 2.0 * np.outer(com, com))


def test_constructor_from_parts_and_pickling():
    import pickle

    S = np.array([[1.0, 0.2, 0.1], [0.2, 2.0, 0.3], [0.1, 0.3, 3.0]])
    M = Moments(2.0, (0.1, 0.2, 0.3), S)
    assert pickle.loads(pickle.dumps(M)) == M
    assert M != Moments(2.0, (0.1, 0.2, 0.3), 2 * S)
    assert sum([M, M, M]) == 3 * M


@pytest.mark.parametrize(
    "bad",
    [
        lambda: Moments.box((0.1, -0.2, 0.3)),
        lambda: Moments.box((0.1, 0.2, 0.3, 0.4)),
        lambda: Moments.cylinder((0, 0, 0), (0, 0, 0), 0.1),
        lambda: Moments.sphere((0, 0, 0), 0.0),
        lambda: Moments.from_inertial(-1.0),
        lambda: Moments.box((0.1, 0.2, np.nan)),
        lambda: Moments.box((1, 1, 1)) * np.inf,
    ],
)
def test_bad_primitives_raise_typed_errors(bad):
    with pytest.raises(faultkin.errors.InvalidArgumentError):
        bad()
