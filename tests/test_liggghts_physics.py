"""Real LIGGGHTS at reduced particle counts: every smoke case runs and measures, and the
responses a DEM engineer insists on come out with contrasts far above DEM noise
(docs/architecture.md: ~1.5-3 deg seed-to-seed on a small pile, 1-2 N on a small tine's draught)."""

from __future__ import annotations

from pathlib import Path

import pytest

from calib.config import load_case
from calib.resources import cases_dir
from calib.runner import Status
from calib.simulation import simulate

CASES = cases_dir()

pytestmark = pytest.mark.liggghts


def smoke(name: str):
    return load_case(CASES / "smoke" / f"{name}.yaml")


@pytest.fixture(scope="module")
def beds(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("beds")


def test_more_rolling_resistance_steeper_pile(tmp_path):
    # the smoke pile runs and measures (one test, two pours: CI's time is counted in pours)
    low = simulate(smoke("aor").with_values({"mu_r": 0.03}), tmp_path / "low")
    high = simulate(smoke("aor").with_values({"mu_r": 0.5}), tmp_path / "high")
    assert low.outcome.status == Status.COMPLETED, low.outcome.message
    assert high.ok, high.outcome.message
    for res in (low, high):
        m = res.measures
        assert 12 < m["angle_deg"] < 40 and m["angle_sd_deg"] > 0
        assert m["particles"] == 1200
    assert (tmp_path / "low" / "result.json").is_file()
    # seen here: 17.8 vs 28.6 deg; one run's noise is ~1.5-3 deg
    assert high.measures["angle_deg"] - low.measures["angle_deg"] > 5.0


def test_a_floor_of_its_own_settles_and_passes(tmp_path):
    # the floor as a fourth atom type: its own bed (create_box 4), and the pass reads it;
    # half the smoke bed (a shallower tool in it) halves the pour and the pass
    case = smoke("sandbin").with_values({"mu_floor": 0.9, "particles.count": 1500, "depth": 0.04})
    res = simulate(case, tmp_path, beds_dir=tmp_path / "beds")
    assert res.ok, res.outcome.message
    assert res.measures["draught_N"] > 0
    fill = next((tmp_path / "beds").rglob("in.fill")).read_text()
    assert "create_box      4 domain" in fill and "primitive type 4 zplane" in fill


def test_deeper_tool_more_draught(tmp_path, beds):
    # also the smoke bin's own check: it runs, writes its force trace and measures
    base = smoke("sandbin")
    shallow = simulate(base.with_values({"depth": 0.05}), tmp_path / "s", beds_dir=beds, bed_case=base)
    deep = simulate(base.with_values({"depth": 0.09}), tmp_path / "d", beds_dir=beds, bed_case=base)
    assert shallow.ok and deep.ok and deep.bed_reused, shallow.outcome.message + deep.outcome.message
    for res, run_dir, depth in ((shallow, tmp_path / "s", 0.05), (deep, tmp_path / "d", 0.09)):
        m = res.measures
        # the depth is taken from the bed's surface in the tool's path, not its mean
        assert m["depth_from"] == "path"
        assert m["tool_bottom_z_m"] == pytest.approx(m["tool_surface_m"] - depth)
        assert 5 < m["draught_N"] < 80 and m["draught_se_N"] > 0 and m["energy_J"] > 0
        assert m["window_m"] == [0.08, 0.19]
        # the bin's side walls, 85 mm from the 30 mm tine, and how far the surface rose there
        assert m["side_wall_gap_m"] == pytest.approx(0.085) and abs(m["side_wall_heave_m"]) < 0.05
        head = (run_dir / "force.csv").read_text().splitlines()[0]
        assert head == "t_s,x_m,Fx_N,Fy_N,Fz_N"
    # one bed, one tool, one window: one surface to measure both depths from
    assert shallow.measures["tool_surface_m"] == deep.measures["tool_surface_m"]
    # seen here: 15.8 vs 38.3 N from one bed
    assert deep.measures["draught_N"] > 1.6 * shallow.measures["draught_N"]


def test_tool_friction_raises_tool_force(tmp_path, beds):
    base = smoke("sandbin")
    lo = simulate(base.with_values({"mu_tool": 0.1}), tmp_path / "lo", beds_dir=beds, bed_case=base)
    hi = simulate(base.with_values({"mu_tool": 0.8}), tmp_path / "hi", beds_dir=beds, bed_case=base)
    assert lo.ok and hi.ok
    assert hi.measures["draught_N"] > 1.15 * lo.measures["draught_N"]
    assert hi.measures["draught_N"] - lo.measures["draught_N"] > 3 * max(
        hi.measures["draught_se_N"], lo.measures["draught_se_N"]
    )


def test_smoke_plough_runs_with_furrow_and_paraview_output(tmp_path):
    res = simulate(smoke("plough").with_values({"run.vtk_every_s": 0.05}), tmp_path)
    assert res.ok, res.outcome.message
    m = res.measures
    assert m["draught_N"] > 50 and m["vertical_N"] < 0  # the blade is pulled down, as in ucgul2020
    # the furrow against the same bed before the pass: a trench, not more than the cut
    assert m["furrow_area_mm2"] > 0 and 0 < m["furrow_over_cut"] < 1.5, m.get("furrow_warning")
    assert len(m["furrow_z_before_m"]) == len(m["furrow_z_m"])
    assert m["bed_bulk_density_kg_m3"] > 1000
    import xml.etree.ElementTree as ET

    frames = ET.parse(tmp_path / "post" / "particles.pvd").getroot().findall(".//DataSet")
    tools = ET.parse(tmp_path / "post" / "tool.pvd").getroot().findall(".//DataSet")
    assert len(frames) >= 3 and len(tools) == len(frames)
    assert all((tmp_path / "post" / d.get("file")).is_file() for d in frames + tools)


def test_cohesion_raises_plough_force(tmp_path):
    base = smoke("plough").with_values({"ced": 1e5})
    on = simulate(base, tmp_path / "on", beds_dir=tmp_path / "beds")
    off = simulate(
        base.with_values({"ced": "off"}), tmp_path / "off", beds_dir=tmp_path / "beds", bed_case=base
    )
    assert on.ok and off.ok and off.bed_reused
    # seen here: 322 vs 166 N
    assert on.measures["draught_N"] > 1.4 * off.measures["draught_N"]
