"""Mesh repair never gives a silent wrong volume."""

import faultkin
import numpy as np
import pytest
import trimesh
from faultkin.errors import MeshError


def _box_without(facets):
    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    drop = np.concatenate([box.facets[i] for i in facets])
    keep = np.setdiff1d(np.arange(len(box.faces)), drop)
    return box, trimesh.Trimesh(box.vertices, box.faces[keep], process=False)


def test_planar_holes_are_filled_exactly():
    box, open_box = _box_without([0])
    m = faultkin.Moments.from_mesh(open_box)
    assert m.m == pytest.approx(6.0, rel=1e-12)
    np.testing.assert_allclose(m.S, faultkin.Moments.box((1.0, 2.0, 3.0)).S, atol=1e-12)


def test_a_bent_hole_is_refused_not_guessed():
    box = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    # two faces that share an edge leave one hole whose edge is not planar
    normals = box.facets_normal
    a = 0
    b = next(i for i in range(1, len(normals)) if abs(normals[a] @ normals[i]) < 0.5)
    _, open_box = _box_without([a, b])
    with pytest.raises(MeshError, match="not planar"):
        faultkin.Moments.from_mesh(open_box)
