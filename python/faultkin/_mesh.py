"""Exact moments of closed triangle meshes, via trimesh (used by ``Moments.from_mesh``)."""

from __future__ import annotations

import os

import numpy as np

from .errors import MeshError


def load_mesh(mesh_or_path):
    """A single ``trimesh.Trimesh`` from a mesh, a scene or a file path; MeshError otherwise."""
    import trimesh

    if isinstance(mesh_or_path, (str, os.PathLike)):
        path = os.fspath(mesh_or_path)
        if not os.path.isfile(path):
            raise MeshError(f"mesh file not found: {path}")
        try:
            loaded = trimesh.load(path, force="mesh", process=True)
        except Exception as exc:  # trimesh raises many types for unreadable files
            raise MeshError(f"cannot read mesh file {path}: {exc}") from exc
        name = path
    else:
        loaded, name = mesh_or_path, "mesh"
    if isinstance(loaded, trimesh.Scene):
        loaded = (
            loaded.to_geometry()
            if hasattr(loaded, "to_geometry")
            else loaded.dump(concatenate=True)
        )
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise MeshError(f"{name} holds no triangle mesh")
    return loaded, name


def _hole_boundaries(mesh) -> list[np.ndarray]:
    """Vertex indices of each connected set of boundary edges (edges used by one face)."""
    import trimesh

    edges = mesh.edges_sorted[trimesh.grouping.group_rows(mesh.edges_sorted, require_count=1)]
    parent = {int(v): int(v) for v in np.unique(edges)}

    def root(v: int) -> int:
        while parent[v] != v:
            parent[v] = parent[parent[v]]
            v = parent[v]
        return v

    for a, b in edges:
        parent[root(int(a))] = root(int(b))
    groups: dict[int, list[int]] = {}
    for v in parent:
        groups.setdefault(root(v), []).append(v)
    return [np.array(g) for g in groups.values()]


def _is_planar(points: np.ndarray) -> bool:
    centred = points - points.mean(axis=0)
    sv = np.linalg.svd(centred, compute_uv=False)
    return len(sv) < 3 or sv[2] <= 1e-6 * max(sv[0], 1e-300)


def closed(mesh, name: str):
    """The mesh itself if watertight, else a repaired copy (merged vertices, filled holes,
    consistent winding); MeshError when it cannot be closed (never a silent wrong volume).
    Only planar holes are filled: a triangulated cap over a bent hole guesses the missing
    surface and would give a wrong volume."""
    import trimesh

    if mesh.is_watertight and mesh.is_winding_consistent:
        return mesh
    fixed = mesh.copy()
    fixed.merge_vertices()
    fixed.update_faces(fixed.nondegenerate_faces())
    fixed.update_faces(fixed.unique_faces())
    for boundary in _hole_boundaries(fixed):
        if not _is_planar(fixed.vertices[boundary]):
            raise MeshError(
                f"{name} is not a closed surface: it has a hole whose edge is not planar "
                f"({len(boundary)} vertices); "
                "filling it would guess the missing surface, so its volume is undefined"
            )
    trimesh.repair.fill_holes(fixed)
    trimesh.repair.fix_normals(fixed)
    if not (fixed.is_watertight and fixed.is_winding_consistent):
        raise MeshError(
            f"{name} is not a closed surface and could not be repaired "
            "(merging vertices and filling holes left it open); its volume is undefined"
        )
    return fixed


def mesh_moments(mesh_or_path):
    """``(m, h, S)`` of the solid bounded by the mesh at unit density, exact for the polyhedron:
    ``m`` the volume, ``h = ∫ r``, ``S = ∫ r rᵀ``, in the mesh's coordinates."""
    mesh, name = load_mesh(mesh_or_path)
    mesh = closed(mesh, name)
    props = mesh.mass_properties  # density 1: mass == volume
    volume = float(props["volume"])
    if volume < 0:  # inward-facing normals
        mesh = mesh.copy()
        mesh.invert()
        props = mesh.mass_properties
        volume = float(props["volume"])
    com = np.asarray(props["center_mass"], dtype=float)
    inertia_com = np.asarray(props["inertia"], dtype=float)  # about the centre of mass
    # inertia J = tr(S_c)·1 − S_c  ⇒  S_c = tr(J)/2·1 − J; then the parallel-axis shift
    s_c = np.trace(inertia_com) / 2.0 * np.eye(3) - inertia_com
    S = s_c + volume * np.outer(com, com)
    return volume, volume * com, S
