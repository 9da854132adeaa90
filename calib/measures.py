"""Lab measures computed from parsed LIGGGHTS output (pure functions, SI units).

* :func:`pile_angle` - angle of repose of a pile from one dump snapshot.
* :func:`steady_force`, :func:`energy_J` - tool forces from a ``fix print`` trace.
* :func:`total_force`, :func:`relative_error`, :func:`ucgul_errors` - comparisons.

Atom tables are DataFrames with at least ``x, y, z, radius`` (m), as returned in
:attr:`calib.parsers.Snapshot.atoms`. Force traces have ``t_s, x_m, Fx_N, Fy_N, Fz_N``
as returned by :func:`calib.parsers.read_fix_print`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.integrate import trapezoid

from calib.parsers import require_columns

_BATCHES = 10  # batch-means batches for the standard error of a steady mean

# Part of every run's identity (calib.identity.run_key): raise it when a measure changes
# what it returns, so that stored results are not reused as if current. A change that
# only one lab test measures raises that test's entry instead, so the other tests' stored
# runs (hours of them) keep their keys.
MEASURES_VERSION = 3  # 3: the furrow against the same bed before the pass, per y column
MEASURES_VERSION_BY_TEST = {"plough": 4}  # 4: both furrow profiles on one grid


def measures_version(test: str) -> int:
    """The version of the measures a run of lab test ``test`` is read with."""
    return MEASURES_VERSION_BY_TEST.get(test, MEASURES_VERSION)


# ------------------------------------------------------------------------ pile angle


@dataclass
class PileAngle:
    """Result of :func:`pile_angle`. Angles in degrees, lengths in metres.

    ``angle_deg`` is the documented measure (mean of the sector fits);
    ``angle_all_deg`` the single all-azimuth fit; ``sector_deg`` one value per sector
    (NaN where that fit failed); ``sector_sd_deg`` the sample SD of the valid sector
    angles (NaN with fewer than two); ``height_m`` the pile height above the floor;
    ``base_radius_m`` the 99th percentile radial distance of bottom-layer particles;
    ``cone_deg`` = atan(height / base radius); ``n_bins`` the radial bins used by the
    all-azimuth fit.
    """

    angle_deg: float
    angle_all_deg: float
    sector_deg: list[float]
    sector_sd_deg: float
    height_m: float
    n_particles: int
    base_radius_m: float
    cone_deg: float
    n_bins: int
    profile_r_m: list[float] = field(default_factory=list)  # all-azimuth surface h(r)
    profile_h_m: list[float] = field(default_factory=list)
    flank_intercept_m: float = math.nan  # the fitted flank h = intercept + slope r
    flank_slope: float = math.nan


def _profile(r: np.ndarray, top: np.ndarray, dr: float) -> tuple[np.ndarray, np.ndarray]:
    """Surface profile h(r): per ring of width ``dr`` (m) the highest particle top.
    Returns ring centres (m) and heights (m) of the occupied rings."""
    idx = (r // dr).astype(np.int64)
    h = np.full(int(idx.max()) + 1, -np.inf)
    np.maximum.at(h, idx, top)  # surface = highest particle top in each ring
    occupied = np.isfinite(h)
    return (np.flatnonzero(occupied) + 0.5) * dr, h[occupied]


def _flank_line(rc: np.ndarray, hc: np.ndarray, lo: float, hi: float) -> tuple[float, float, int]:
    """Straight line h = a + b r through the flank of a profile: beyond the peak and
    between ``lo`` and ``hi`` of its height (the cap and the toe excluded). Returns
    (intercept a in m, slope b, bins used); NaNs with fewer than 3 bins."""
    hmax = hc.max()
    sel = (rc > rc[np.argmax(hc)]) & (hc > lo * hmax) & (hc < hi * hmax)
    n = int(sel.sum())
    if n < 3:
        return math.nan, math.nan, n
    slope, intercept = np.polyfit(rc[sel], hc[sel], 1)
    return float(intercept), float(slope), n


def _flank_fit(r: np.ndarray, top: np.ndarray, dr: float, lo: float, hi: float) -> tuple[float, int]:
    """Fit the flank of a surface profile; return (angle_deg or NaN, bins used).

    r, top: shape (n,), radial distance and particle top height above the floor (m).
    """
    if len(r) == 0:
        return math.nan, 0
    _, slope, n = _flank_line(*_profile(r, top, dr), lo, hi)
    return (math.degrees(math.atan(-slope)) if n >= 3 else math.nan), n


def pile_angle(
    atoms: pd.DataFrame,
    sectors: int = 8,
    lo: float = 0.15,
    hi: float = 0.85,
    max_z: float | None = None,
    floor_z: float | None = None,
) -> PileAngle:
    """Angle of repose of a pile of spheres.

    Method: particles with ``z > max_z`` (if given; e.g. stuck in a lifted cylinder)
    are dropped. The centre is the mean (x, y) of the particles; heights are measured
    from ``floor_z`` (default: the lowest particle bottom, min(z - radius), i.e. the
    plate). Radial bins of width one mean diameter get a surface height
    h = max(z + radius) of their particles. A straight line is fitted to h(r) over the
    bins beyond the peak with ``lo * hmax < h < hi * hmax``; angle = atan(-slope).
    Each of ``sectors`` equal azimuthal sectors is fitted the same way (its own hmax);
    ``angle_deg`` is the mean of the successful sector fits (the documented measure,
    less noisy than the all-azimuth fit), falling back to the all-azimuth fit if no
    sector fit succeeds.

    ``atoms``: shape (n, >=4) with ``x, y, z, radius`` (m). Raises ValueError for
    missing columns, or when fewer than 3 bins qualify in the all-azimuth fit.
    """
    require_columns(atoms, ("x", "y", "z", "radius"), "pile_angle")
    _check_pile_args(sectors, lo, hi)
    df = atoms if max_z is None else atoms[atoms["z"] <= max_z]
    x, y, z, rad = (df[c].to_numpy(dtype=float) for c in ("x", "y", "z", "radius"))
    n = len(x)
    hint = "(rolling resistance 0? particles lost?)"
    if n == 0:
        raise ValueError(f"no pile formed: no particles below max_z={max_z} {hint}")
    z0 = float(np.min(z - rad)) if floor_z is None else float(floor_z)
    xc, yc = x.mean(), y.mean()
    r = np.hypot(x - xc, y - yc)
    top = z + rad - z0
    rmean = float(rad.mean())
    dr = 2.0 * rmean
    # the all-azimuth profile and its flank: one fit gives the angle and the drawn line
    rc, hc = _profile(r, top, dr)
    intercept, slope, nbins = _flank_line(rc, hc, lo, hi)
    angle_all = math.degrees(math.atan(-slope)) if nbins >= 3 else math.nan
    height = float(top.max())
    if nbins < 3:
        raise ValueError(
            f"no pile formed: only {nbins} radial bins on the flank between {lo:.0%} and "
            f"{hi:.0%} of the peak height ({n} particles, height {height * 1e3:.1f} mm, "
            f"{height / dr:.1f} diameters) {hint}"
        )
    sector_deg = _sector_angles(np.arctan2(y - yc, x - xc), r, top, dr, lo, hi, sectors)
    valid = np.array([a for a in sector_deg if not math.isnan(a)])
    angle = float(valid.mean()) if len(valid) else angle_all
    sector_sd = float(valid.std(ddof=1)) if len(valid) > 1 else math.nan
    bottom = (z - z0) < 2.5 * rmean  # first layer or so, where the base ends
    base = float(np.percentile(r[bottom], 99)) if bottom.any() else float(r.max())
    cone = math.degrees(math.atan2(height, base)) if base > 0 else math.nan
    return PileAngle(
        profile_r_m=[float(v) for v in rc],
        profile_h_m=[float(v) for v in hc],
        flank_intercept_m=intercept,
        flank_slope=slope,
        angle_deg=angle,
        angle_all_deg=angle_all,
        sector_deg=sector_deg,
        sector_sd_deg=sector_sd,
        height_m=height,
        n_particles=n,
        base_radius_m=base,
        cone_deg=cone,
        n_bins=nbins,
    )


def _check_pile_args(sectors: int, lo: float, hi: float) -> None:
    if sectors < 1:
        raise ValueError(f"pile_angle: sectors must be >= 1, got {sectors}")
    if not 0.0 <= lo < hi <= 1.0:
        raise ValueError(f"pile_angle: need 0 <= lo < hi <= 1, not {lo}, {hi}")


def _sector_angles(
    theta: np.ndarray, r: np.ndarray, top: np.ndarray, dr: float, lo: float, hi: float, sectors: int
) -> list[float]:
    """The flank angle (deg, NaN where too few bins) of each of ``sectors`` equal azimuthal
    sectors; theta (rad), r and top (m) per particle, shape (n,)."""
    sec = np.minimum(((theta + np.pi) / (2 * np.pi) * sectors).astype(np.int64), sectors - 1)
    return [_flank_fit(r[sec == k], top[sec == k], dr, lo, hi)[0] for k in range(sectors)]


# ------------------------------------------------------------------------ tool force


@dataclass
class SteadyForce:
    """Steady-state tool forces (N) over a travel window (m).

    Means, sample SDs (ddof=1) and batch-means standard errors of the mean of the
    draught ``Fx_N``, the vertical force ``Fz_N`` (force of the soil on the tool,
    +z up) and the lateral force ``Fy_N`` (mean only; NaN when the trace has none).
    """

    draught_N: float
    draught_sd_N: float
    draught_se_N: float
    vertical_N: float
    vertical_sd_N: float
    vertical_se_N: float
    lateral_N: float
    n_samples: int
    window_m: tuple[float, float]


def _sd(v: np.ndarray) -> float:
    """Sample SD (ddof=1) of shape (n,) values; NaN for n < 2."""
    return float(v.std(ddof=1)) if len(v) > 1 else math.nan


def _batch_se(v: np.ndarray, batches: int = _BATCHES) -> float:
    """Batch-means standard error of the mean of a time-ordered series, shape (n,).

    ``batches`` contiguous near-equal batches; SE = SD(batch means) / sqrt(batches).
    Batches longer than the correlation time are nearly independent, so this does not
    understate the error as SD / sqrt(n) does for autocorrelated DEM forces.
    """
    n = len(v)
    if n < 2:
        return math.nan
    k = min(batches, n)
    means = np.array([b.mean() for b in np.array_split(v, k)])
    return float(means.std(ddof=1) / math.sqrt(k))


def _resolve_window(
    x: np.ndarray,
    window_m: tuple[float, float] | None,
    active_length_m: float | None,
    travel_from_m: float | None,
) -> tuple[float, float]:
    xmin, xmax = float(np.nanmin(x)), float(np.nanmax(x))
    if window_m is not None:
        if active_length_m is not None or travel_from_m is not None:
            raise ValueError("steady_force: give window_m, or active_length_m/travel_from_m, not both")
        x0, x1 = (float(v) for v in window_m)
    elif travel_from_m is not None:
        x0 = float(travel_from_m)
        x1 = xmax if active_length_m is None else min(xmax, x0 + float(active_length_m))
    elif active_length_m is not None:
        if active_length_m <= 0:
            raise ValueError(f"steady_force: active_length_m must be > 0, got {active_length_m}")
        x0, x1 = xmax - float(active_length_m), xmax
    else:
        x0, x1 = xmin, xmax
    if x0 > x1:
        raise ValueError(f"steady_force: window start {x0} m is after its end {x1} m")
    return x0, x1


def steady_force(
    trace: pd.DataFrame,
    window_m: tuple[float, float] | None = None,
    active_length_m: float | None = None,
    travel_from_m: float | None = None,
) -> SteadyForce:
    """Steady draught and vertical force of a tool over a window of its travel.

    Args:
        trace: rows in time order with ``x_m`` (tool travel from its start, m),
            ``Fx_N`` (draught, positive against travel), ``Fz_N`` (+z up, soil on
            tool), optional ``Fy_N`` and ``t_s`` (rows are sorted by t_s if present).
        window_m: (x0, x1); rows with x0 <= x_m <= x1 are used.
        active_length_m: without window_m, the last ``active_length_m`` of travel.
        travel_from_m: without window_m, the travel from this x on (to the end, or to
            travel_from_m + active_length_m when both are given).
            With none of the three, the whole trace is used.

    The SEs are batch means over 10 contiguous batches (see :func:`_batch_se`).

    Raises:
        ValueError: missing columns, or no sample in the window (the message names
            the window and the travel range of the trace).
    """
    require_columns(trace, ("x_m", "Fx_N", "Fz_N"), "steady_force")
    df = trace.sort_values("t_s", kind="stable") if "t_s" in trace.columns else trace
    df = df.dropna(subset=["x_m", "Fx_N", "Fz_N"])
    if df.empty:
        raise ValueError("steady_force: the force trace has no complete rows")
    x = df["x_m"].to_numpy(dtype=float)
    x0, x1 = _resolve_window(x, window_m, active_length_m, travel_from_m)
    sel = (x >= x0) & (x <= x1)
    if not sel.any():
        raise ValueError(
            f"steady_force: window x_m in [{x0:.4g}, {x1:.4g}] m holds no samples; the trace "
            f"covers x_m {x.min():.4g} .. {x.max():.4g} m ({len(x)} rows)"
        )
    fx = df["Fx_N"].to_numpy(dtype=float)[sel]
    fz = df["Fz_N"].to_numpy(dtype=float)[sel]
    lateral = float(df["Fy_N"].to_numpy(dtype=float)[sel].mean()) if "Fy_N" in df.columns else math.nan
    n = int(sel.sum())
    return SteadyForce(
        draught_N=float(fx.mean()),
        draught_sd_N=_sd(fx),
        draught_se_N=_batch_se(fx),
        vertical_N=float(fz.mean()),
        vertical_sd_N=_sd(fz),
        vertical_se_N=_batch_se(fz),
        lateral_N=lateral,
        n_samples=n,
        window_m=(x0, x1),
    )


def energy_J(trace: pd.DataFrame, window_m: tuple[float, float] | None = None) -> float:
    """Work of the draught over a travel window: integral of Fx_N dx_m, J.

    Rows are sorted by ``x_m``; Fx is linearly interpolated at the window edges, so a
    constant F over a window of length L gives F*L; then the trapezoid rule. Only the
    part of the window the trace covers counts; ``window_m=None`` takes the whole trace.

    Raises:
        ValueError: missing columns, < 2 samples, or a window outside the trace.
    """
    require_columns(trace, ("x_m", "Fx_N"), "energy_J")
    df = trace.dropna(subset=["x_m", "Fx_N"]).sort_values("x_m", kind="stable")
    x = df["x_m"].to_numpy(dtype=float)
    f = df["Fx_N"].to_numpy(dtype=float)
    if len(x) < 2:
        raise ValueError(f"energy_J: need at least 2 samples, the trace has {len(x)}")
    x0, x1 = (float(x[0]), float(x[-1])) if window_m is None else map(float, window_m)
    a, b = max(x0, float(x[0])), min(x1, float(x[-1]))
    inner = (x > a) & (x < b)
    if b <= a:
        raise ValueError(
            f"energy_J: window [{x0:.4g}, {x1:.4g}] m does not overlap the trace "
            f"x_m {x[0]:.4g} .. {x[-1]:.4g} m"
        )
    xs = np.concatenate(([a], x[inner], [b]))
    fs = np.concatenate(([np.interp(a, x, f)], f[inner], [np.interp(b, x, f)]))
    return float(trapezoid(fs, xs))


# ------------------------------------------------------------------------ comparison


def total_force(draught_N: float, vertical_N: float) -> float:
    """Magnitude of the draught-vertical resultant, sqrt(d^2 + v^2), N."""
    return math.hypot(draught_N, vertical_N)


def relative_error(sim: float, meas: float) -> float:
    """Unsigned relative error |sim - meas| / |meas| (a fraction, not percent)."""
    if meas == 0:
        raise ValueError("relative_error: the measured value is 0")
    return abs(sim - meas) / abs(meas)


def ucgul_errors(
    sim_draught: float, sim_vertical: float, meas_draught: float, meas_vertical: float
) -> tuple[float, float]:
    """Ucgul's force errors (E_d, E_v), fractions of the measured total force.

    E_d = |md - sd| / F, E_v = |mv - sv| / F with F = sqrt(md^2 + mv^2): normalising
    both by the total keeps a small vertical force from inflating its error.
    """
    ftot = total_force(meas_draught, meas_vertical)
    if ftot == 0:
        raise ValueError("ucgul_errors: the measured total force is 0")
    e_d = abs(meas_draught - sim_draught) / ftot
    return e_d, abs(meas_vertical - sim_vertical) / ftot


# ------------------------------------------------------------------------ bed density


def fill_bulk_density(mass_kg: float, zcm_m: float, inner_radius_m: float) -> float:
    """Bulk density (kg/m³) of a settled fill in a cylinder of ``inner_radius_m`` on a
    plate at z = 0, from its mass (kg) and the height of its centre of mass (m).

    A level column of height H has its centre of mass at H/2, so H = 2 zcm: the mean over
    every particle, steadier than the top surface, which one grain can raise."""
    if not (mass_kg > 0 and zcm_m > 0 and inner_radius_m > 0):
        raise ValueError(
            f"fill: mass {mass_kg} kg, centre height {zcm_m} m and radius {inner_radius_m} m must be > 0"
        )
    return mass_kg / (math.pi * inner_radius_m**2 * 2.0 * zcm_m)


def packing_fraction(
    atoms: pd.DataFrame,
    x_range_m: tuple[float, float],
    y_range_m: tuple[float, float],
    z_range_m: tuple[float, float],
) -> float:
    """Solid volume fraction of a box inside a bed: the volume of the spheres whose
    centres lie in the box over the box's volume (unbiased away from walls and surface).
    ``atoms`` needs x, y, z, radius (m)."""
    require_columns(atoms, ("x", "y", "z", "radius"), "packing_fraction")
    (x0, x1), (y0, y1), (z0, z1) = x_range_m, y_range_m, z_range_m
    if x1 <= x0 or y1 <= y0 or z1 <= z0:
        raise ValueError(f"packing_fraction: empty box x {x_range_m}, y {y_range_m}, z {z_range_m}")
    a = atoms
    m = (a.x >= x0) & (a.x < x1) & (a.y >= y0) & (a.y < y1) & (a.z >= z0) & (a.z < z1)
    solid = float(np.sum(4.0 / 3.0 * math.pi * a.radius[m].to_numpy() ** 3))
    return solid / ((x1 - x0) * (y1 - y0) * (z1 - z0))
