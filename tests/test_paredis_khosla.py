"""The PK section of the report (quick settings): its results keys and the paper's numbers."""

from __future__ import annotations

import json
import math

import pytest
from faultkin.papers import Section, paredis_khosla


@pytest.fixture(scope="module")
def section(tmp_path_factory):
    out = tmp_path_factory.mktemp("pk")
    return out, paredis_khosla.reproduce(str(out), quick=True)


def test_section_shape_and_figures(section):
    out, s = section
    assert isinstance(s, Section) and s.key == "paredis_khosla"
    for f in s.figures:
        assert (out / f).stat().st_size > 1000, f
    assert {"pk_fig1a.png", "pk_fig1b.png", "pk_template5_xz.png"} <= set(s.figures)
    json.dumps(s.results)  # serialisable
    for f in s.figures:
        assert f in s.html


def test_results_keys_and_paper_numbers(section):
    _, s = section
    r = s.results
    assert r["reliability"]["crossover"] == pytest.approx(1 / 7, abs=1e-12)
    assert r["reliability"]["coefficients"]["ft_8dof_7_of_8"][:4] == [0, 0, 28, -112]
    assert r["reliability"]["coefficients"]["series_6dof"][:3] == [0, 6, -15]
    f = r["ftws"]
    assert f["planar4"]["r_min"] == pytest.approx(0.0, abs=1e-12)
    assert f["planar4"]["r_max"] == pytest.approx(2.0, abs=0.05)
    assert f["planar3"]["r_min"] == pytest.approx(1.0, abs=0.05)
    assert f["planar3"]["r_max"] == pytest.approx(1.0, abs=0.05)
    assert f["planar6_k2"]["r_max"] == pytest.approx(2.0, abs=0.05)
    for row in f["table_3_1"]:
        assert all(v for key, v in row.items() if key != "k"), row
    t5 = f["template5"]
    assert set(t5) >= {"iou", "area", "analytic_area", "volume"}
    assert t5["iou"] > 0.95
    assert t5["analytic_area"] == pytest.approx(4 * math.sqrt(3) + 8 * math.pi / 3)
    assert t5["area"] == pytest.approx(t5["analytic_area"], rel=0.1)
    assert t5["volume"] == pytest.approx(4 * math.pi * (math.sqrt(3) + 2 * math.pi / 3), rel=0.12)
    t8 = f["template8"]
    assert t8["trials"] >= 100 and t8["success_rate"] > 0.95
    assert t8["successes"] == round(t8["success_rate"] * t8["trials"])
