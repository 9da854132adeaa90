"""Tests of calib.measures on synthetic piles, force traces and furrows."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from calib.measures import (
    energy_J,
    fill_bulk_density,
    pile_angle,
    relative_error,
    steady_force,
    total_force,
    ucgul_errors,
)
from calib.surface import furrow_area_m2, furrow_profile


def _cone(angle_deg: float, height: float = 0.06, rad: float = 0.0015, seed: int = 1):
    """Spheres on a jittered cubic lattice filling a cone of the given slope."""
    rng = np.random.default_rng(seed)
    d = 2 * rad
    base = height / math.tan(math.radians(angle_deg))
    g = np.arange(-base, base + d, d)
    x, y, z = np.meshgrid(g, g, np.arange(rad, height, d), indexing="ij")
    x, y, z = (a.ravel() + rng.uniform(-0.1, 0.1, a.size) * rad for a in (x, y, z))
    surface = height - math.tan(math.radians(angle_deg)) * np.hypot(x, y)
    keep = (z + rad <= surface) & (z >= rad * 0.9)
    n = int(keep.sum())
    return pd.DataFrame(
        {"id": np.arange(1, n + 1), "x": x[keep] + 0.01, "y": y[keep] - 0.02,
         "z": z[keep], "radius": np.full(n, rad)}
    )  # fmt: skip


@pytest.mark.parametrize("angle", [25.0, 30.0, 35.0])
def test_pile_angle_of_synthetic_cone(angle: float) -> None:
    res = pile_angle(_cone(angle))
    assert res.angle_deg == pytest.approx(angle, abs=1.5)
    assert res.angle_all_deg == pytest.approx(angle, abs=1.5)
    assert len(res.sector_deg) == 8
    assert all(abs(a - angle) < 3.0 for a in res.sector_deg)
    assert 0 <= res.sector_sd_deg < 2.0
    assert res.height_m == pytest.approx(0.06, abs=0.004)
    assert res.cone_deg == pytest.approx(angle, abs=3.0)
    assert res.n_bins >= 3


def test_pile_angle_drops_particles_above_max_z() -> None:
    atoms = _cone(30.0)
    stuck = pd.DataFrame(
        {"id": [10**6, 10**6 + 1], "x": [0.01, 0.012], "y": [-0.02, -0.02],
         "z": [0.2, 0.21], "radius": [0.0015, 0.0015]}
    )  # fmt: skip
    both = pd.concat([atoms, stuck], ignore_index=True)
    res = pile_angle(both, max_z=0.1)
    assert res.n_particles == len(atoms)
    assert res.angle_deg == pytest.approx(30.0, abs=1.5)


def test_pile_angle_no_pile() -> None:
    g = np.arange(-0.05, 0.05, 0.003)
    x, y = (a.ravel() for a in np.meshgrid(g, g))
    flat = pd.DataFrame({"x": x, "y": y, "z": 0.0015, "radius": 0.0015})
    with pytest.raises(ValueError, match="no pile formed"):
        pile_angle(flat)
    with pytest.raises(ValueError, match="missing column"):
        pile_angle(flat.drop(columns="radius"))


def _trace(seed: int = 3) -> pd.DataFrame:
    """Tool at 0.1 m/s for 0.3 m, 1 ms samples: ramp to 50 N, AR(1) noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(1, 3001) * 1e-3
    x = 0.1 * t
    noise = np.zeros_like(t)
    for i in range(1, len(t)):  # correlated like DEM force samples
        noise[i] = 0.9 * noise[i - 1] + rng.normal(0, 1.0)
    fx = np.minimum(x / 0.1, 1.0) * 50.0 + noise
    fz = np.minimum(x / 0.1, 1.0) * 10.0 + 0.5 * noise
    return pd.DataFrame({"t_s": t, "x_m": x, "Fx_N": fx, "Fy_N": 0.1, "Fz_N": fz})


def test_steady_force_window() -> None:
    tr = _trace()
    res = steady_force(tr, window_m=(0.1, 0.3))
    sel = (tr["x_m"] >= 0.1) & (tr["x_m"] <= 0.3)
    assert res.n_samples == int(sel.sum())
    assert res.draught_N == pytest.approx(tr.loc[sel, "Fx_N"].mean())
    assert res.draught_N == pytest.approx(50.0, abs=4 * res.draught_se_N)
    assert res.vertical_N == pytest.approx(10.0, abs=4 * res.vertical_se_N)
    assert res.lateral_N == pytest.approx(0.1)
    assert res.draught_sd_N == pytest.approx(tr.loc[sel, "Fx_N"].std(ddof=1))
    # Autocorrelated samples: batch means give a larger SE than SD/sqrt(n).
    assert res.draught_se_N > 1.5 * res.draught_sd_N / math.sqrt(res.n_samples)
    assert res.window_m == (0.1, 0.3)


def test_steady_force_window_choices() -> None:
    tr = _trace()
    last = steady_force(tr, active_length_m=0.1)
    assert last.window_m == pytest.approx((0.2, 0.3))
    frm = steady_force(tr, travel_from_m=0.15)
    assert frm.window_m == pytest.approx((0.15, 0.3))
    both = steady_force(tr, travel_from_m=0.1, active_length_m=0.05)
    assert both.window_m == pytest.approx((0.1, 0.15))
    assert steady_force(tr).n_samples == len(tr)
    with pytest.raises(ValueError, match=r"\[0\.5, 0\.6\].*0\.0001 \.\. 0\.3"):
        steady_force(tr, window_m=(0.5, 0.6))
    with pytest.raises(ValueError, match="not both"):
        steady_force(tr, window_m=(0.1, 0.2), active_length_m=0.1)


def test_energy_constant_force() -> None:
    x = np.sort(np.random.default_rng(0).uniform(0.0, 0.4, 200))
    tr = pd.DataFrame({"x_m": x[::-1], "Fx_N": 20.0})  # unsorted on purpose
    assert energy_J(tr, (0.1, 0.25)) == pytest.approx(20.0 * 0.15, rel=1e-12)
    ramp = pd.DataFrame({"x_m": np.linspace(0, 1, 11), "Fx_N": np.linspace(0, 10, 11)})
    assert energy_J(ramp, None) == pytest.approx(5.0)
    with pytest.raises(ValueError, match="does not overlap"):
        energy_J(tr, (1.0, 2.0))


def _trapezoid_furrow(y: np.ndarray, zref: float, top: float, bottom: float, depth: float):
    """Surface of a furrow: flat at zref, sides sloping to a flat bottom."""
    half_t, half_b = top / 2, bottom / 2
    s = np.clip((half_t - np.abs(y)) / (half_t - half_b), 0.0, 1.0)
    return zref - depth * s


def test_furrow_area_analytic() -> None:
    zref, top, bottom, depth = 0.1, 0.1, 0.04, 0.03
    exact = 0.5 * (top + bottom) * depth
    y = np.linspace(-0.15, 0.15, 301)  # kinks at +-0.05, +-0.02 fall on samples
    z = _trapezoid_furrow(y, zref, top, bottom, depth)
    assert furrow_area_m2(y, z, zref) == pytest.approx(exact, rel=1e-9)
    # Ridges above zref do not count; NaNs are skipped; order does not matter.
    z2 = z + np.where(np.abs(y) > 0.08, 0.01, 0.0)
    z2[[10, 150]] = np.nan
    assert furrow_area_m2(y[::-1], z2[::-1], zref) == pytest.approx(exact, rel=1e-3)
    # Off-grid kinks: the zero crossings are split exactly, error stays small.
    y3 = np.linspace(-0.15, 0.15, 97)
    z3 = _trapezoid_furrow(y3, zref, top, bottom, depth)
    assert furrow_area_m2(y3, z3, zref) == pytest.approx(exact, rel=0.01)


def test_furrow_profile_of_particles() -> None:
    zref, top, bottom, depth, rad = 0.1, 0.1, 0.04, 0.03, 0.001
    d = 2 * rad
    xs = np.arange(0.0, 0.2, d) + rad
    ys = np.arange(-0.15, 0.15, d) + rad
    x, y = (a.ravel() for a in np.meshgrid(xs, ys, indexing="ij"))
    ztop = _trapezoid_furrow(y, zref, top, bottom, depth)
    # A top particle per column plus one buried below it.
    atoms = pd.DataFrame(
        {"x": np.concatenate([x, x]), "y": np.concatenate([y, y]),
         "z": np.concatenate([ztop - rad, ztop - 5 * rad]), "radius": rad}
    )  # fmt: skip
    yp, zp = furrow_profile(atoms, (0.0, 0.2), (-0.15, 0.15))
    assert yp.shape == zp.shape == (150,)
    assert np.allclose(zp, _trapezoid_furrow(yp, zref, top, bottom, depth))
    area = furrow_area_m2(yp, zp, zref)
    assert area == pytest.approx(0.5 * (top + bottom) * depth, rel=0.01)
    # Columns outside the particles are NaN.
    yw, zw = furrow_profile(atoms, (0.0, 0.2), (0.15, 0.2), cell_m=d)
    assert np.isnan(zw).all() and len(yw) == 25


def test_force_comparisons() -> None:
    assert total_force(30.0, 40.0) == pytest.approx(50.0)
    assert relative_error(55.0, 50.0) == pytest.approx(0.1)
    assert relative_error(45.0, 50.0) == pytest.approx(0.1)
    e_d, e_v = ucgul_errors(33.0, 36.0, 30.0, 40.0)
    assert (e_d, e_v) == (pytest.approx(0.06), pytest.approx(0.08))
    with pytest.raises(ValueError):
        relative_error(1.0, 0.0)
    with pytest.raises(ValueError):
        ucgul_errors(1.0, 1.0, 0.0, 0.0)


def test_packing_fraction_of_a_simple_cubic_lattice() -> None:
    from calib.measures import packing_fraction

    g = np.arange(0.005, 0.2, 0.01)  # spheres of r 5 mm touching on a 10 mm lattice
    x, y, z = (a.ravel() for a in np.meshgrid(g, g, g))
    atoms = pd.DataFrame({"x": x, "y": y, "z": z, "radius": 0.005})
    phi = packing_fraction(atoms, (0.05, 0.15), (0.05, 0.15), (0.05, 0.15))
    assert phi == pytest.approx(np.pi / 6, rel=1e-6)


def test_ols_and_known_scatter_wls_match_textbook_values() -> None:
    from scipy import stats as st

    from calib.stats import ols, wls_known_scatter

    rng = np.random.default_rng(3)
    x = np.linspace(0, 1, 30)
    y = 2.0 + 3.0 * x + rng.normal(0, 0.1, 30)
    fit = ols(y, x[:, None])
    ref = st.linregress(x, y)
    assert fit.params[1] == pytest.approx(ref.slope) and fit.pvalues[1] == pytest.approx(ref.pvalue, rel=1e-6)
    assert fit.rsquared == pytest.approx(ref.rvalue**2)
    # known unit scatter: the slope's sd is 1/sqrt(sum w (x - xbar)^2)
    w = np.full(30, 1 / 0.1**2)
    wf = wls_known_scatter(y, x, w)
    se = 1 / np.sqrt(np.sum(w * (x - x.mean()) ** 2))
    assert wf.params[1] == pytest.approx(ref.slope)
    assert wf.pvalues[1] == pytest.approx(2 * st.norm.sf(abs(ref.slope) / se))


def test_fill_bulk_density_from_mass_and_centre_height():
    # a 0.1 m column of 1 kg in a 0.05 m radius cylinder: centre at 0.05 m
    rho = fill_bulk_density(1.0, 0.05, 0.05)
    assert rho == pytest.approx(1.0 / (math.pi * 0.05**2 * 0.1))
    with pytest.raises(ValueError, match="must be > 0"):
        fill_bulk_density(1.0, 0.0, 0.05)


def _dump(path: Path, x: np.ndarray, y: np.ndarray, z: np.ndarray, r: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = "".join(
        f"{i + 1} 1 {a} {b} {c} {d} 0 0 0\n" for i, (a, b, c, d) in enumerate(zip(x, y, z, r, strict=True))
    )
    path.write_text(
        f"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{len(x)}\nITEM: BOX BOUNDS ff ff ff\n"
        "0 1\n-0.2 0.2\n0 0.3\nITEM: ATOMS id type x y z radius vx vy vz\n" + rows
    )


def test_furrow_lines_up_polydisperse_profiles(tmp_path) -> None:
    # a ucgul2020 smoke pass failed here: each profile sized its cells from its own mean
    # radius, so a polydisperse bed whose pass sorted the sizes (larger spheres left on
    # top) gave the two profiles different cell counts
    from calib.config import load_case
    from calib.resources import cases_dir
    from calib.simulation.bin import _furrow, _Surfaces

    case = load_case(cases_dir() / "ucgul2020" / "smoke.yaml")
    rad = case["particles"]["radius_m"]
    width = case["bin"]["width_m"]
    rng = np.random.default_rng(0)
    n = 4000
    x = rng.uniform(0.0, 1.0, n)
    y = rng.uniform(-width / 2, width / 2, n)
    z = rng.uniform(0.0, 0.2, n)
    _dump(tmp_path / "bed" / "post" / "final.dump", x, y, z, rng.uniform(0.75, 1.5, n) * rad)
    cut = np.abs(y) < 0.1  # the tool took the top 5 cm out of a 0.2 m wide strip
    z_after = np.where(cut & (z > 0.15), z - 0.05, z)
    _dump(tmp_path / "run" / "post" / "final.dump", x, y, z_after, rng.uniform(1.2, 1.5, n) * rad)
    s = _Surfaces(tmp_path / "run" / "post" / "final.dump", tmp_path / "bed" / "post" / "final.dump")
    out = _furrow(s.after, s.before, case, 0.9, (0.2, 0.8), [[0, -0.1, 0], [0.3, 0.1, 0.2]])
    assert "furrow_error" not in out
    assert len(out["furrow_y_m"]) == len(out["furrow_z_before_m"])
    assert out["furrow_area_mm2"] > 0


def test_side_heave_sees_the_surface_rise_at_the_walls():
    from calib.surface import side_heave_m

    # a flat layer of 2 mm spheres, 0.1 m wide; after the pass the columns by the walls rose
    g = np.arange(0.001, 0.1, 0.002)
    x, y = (a.ravel() for a in np.meshgrid(g, g - 0.05, indexing="ij"))
    flat = pd.DataFrame({"x": x, "y": y, "z": 0.02, "radius": 0.001})
    raised = flat.assign(z=np.where(np.abs(flat.y) > 0.04, 0.026, 0.02))
    lo, hi = side_heave_m(raised, flat, (0.0, 0.1), (-0.046, 0.046), 0.004)
    assert lo == pytest.approx(0.006) and hi == pytest.approx(0.006)
    assert side_heave_m(flat, flat, (0.0, 0.1), (-0.046, 0.046), 0.004) == (0.0, 0.0)


def _domed_bed(case, centre_m: float, wall_m: float) -> pd.DataFrame:
    """One layer of a case's spheres whose tops rise from ``wall_m`` at the side walls to
    ``centre_m`` on the bin's axis (a poured bed sinks at its walls)."""
    b, r = case["bin"], case["particles"]["radius_m"]
    gx = np.arange(r, b["length_m"], 2 * r)
    gy = np.arange(-b["width_m"] / 2 + r, b["width_m"] / 2, 2 * r)
    x, y = (a.ravel() for a in np.meshgrid(gx, gy, indexing="ij"))
    top = wall_m + (centre_m - wall_m) * (1 - (2 * y / b["width_m"]) ** 2)
    return pd.DataFrame({"x": x, "y": y, "z": top - r, "radius": r})


def test_the_tool_depth_is_taken_from_the_surface_in_its_path():
    # ucgul2020's beds stand 27 mm higher under the tool than on average (their surface
    # sinks at the walls and ends): from the whole bed's mean, test 6 cut a fifth deeper
    from calib.beds import bed_surface_m
    from calib.config import load_case
    from calib.decks import tool_footprint_m
    from calib.resources import cases_dir
    from calib.simulation.bin import tool_path_surface_m

    case = load_case(cases_dir() / "ucgul2020" / "smoke.yaml")
    bed = _domed_bed(case, 0.30, 0.20)
    (x0, x1), (y0, y1) = tool_footprint_m(case)
    # the share's width (the mouldboard's wing reaches wider, higher up), and the stretch
    # the front crosses while steady
    assert (y0, y1) == pytest.approx((-case["tool"]["width_m"] / 2, case["tool"]["width_m"] / 2))
    gap = case["tool"]["start_gap_m"]
    assert (x0, x1) == pytest.approx(
        (case["measure"]["window_m"][0] - gap, case["measure"]["window_m"][1] - gap)
    )
    half_w = case["bin"]["width_m"] / 2
    # the mean of the dome's height over the share's span
    y = np.linspace(y0, y1, 2001)
    expect = float(np.mean(0.20 + 0.10 * (1 - (y / half_w) ** 2)))
    path = tool_path_surface_m(bed, case)
    assert path == pytest.approx(expect, abs=0.01)
    assert path > bed_surface_m(bed, case) + 0.003  # the mean over the whole bed sits lower


def test_depth_from_defaults_to_the_path_and_bed_keeps_the_old_keys():
    from calib.config import load_case
    from calib.identity import run_key, stated_case
    from calib.resources import cases_dir

    case = load_case(cases_dir() / "ucgul2020" / "smoke.yaml")
    assert case["tool"]["depth_from"] == "path"
    assert stated_case(case)["tool"]["depth_from"] == "path"  # a new key: such runs rerun
    old = case.with_values({"tool.depth_from": "bed"})
    assert "depth_from" not in stated_case(old)["tool"]  # runs stored before it keep theirs
    assert run_key(case) != run_key(old)
    # a pile reads no tool section: the new default must not change its key
    assert "tool" not in stated_case(load_case(cases_dir() / "smoke" / "aor.yaml"))


def test_a_window_outside_the_bin_is_refused_before_liggghts():
    from calib.config import load_case
    from calib.decks import tool_footprint_m
    from calib.errors import ConfigError
    from calib.resources import cases_dir

    case = load_case(cases_dir() / "ucgul2020" / "smoke.yaml")
    far = case.with_values({"measure.window_m": [5.0, 6.0], "tool.travel_m": 6.0})
    with pytest.raises(ConfigError, match="measure.window_m"):
        tool_footprint_m(far)
