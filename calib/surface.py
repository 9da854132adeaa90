"""The bed's surface after a tool pass (pure functions, SI units): the furrow across the
travel direction against the same bed before the pass, and how far the surface rose
beside the tool at the side walls (a bin too narrow for the tool's failure zone).

Atom tables are DataFrames with at least ``x, y, z, radius`` (m)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from calib.parsers import require_columns


def _cells(lo: float, hi: float, cell: float) -> tuple[int, float]:
    """Number of cells tiling [lo, hi) exactly, and their width (close to ``cell``)."""
    if hi <= lo:
        raise ValueError(f"furrow_profile: empty range ({lo}, {hi})")
    k = max(1, round((hi - lo) / cell))
    return k, (hi - lo) / k


def furrow_profile(
    atoms: pd.DataFrame,
    x_range_m: tuple[float, float],
    y_range_m: tuple[float, float],
    cell_m: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Surface height profile across the travel direction, averaged along it.

    Particles with x0 <= x < x1 and y0 <= y < y1 are binned on an (x cell, y cell)
    grid; each column's surface is max(z + radius). The profile at each y cell is the
    mean over the x cells that hold particles. ``cell_m`` defaults to 2 * mean radius
    (of the particles in the region), and is adjusted slightly so that whole cells
    tile each range.

    Returns:
        (y_m, z_m): both shape (K,), the y cell centres and surface heights (m);
        NaN where no x cell of that y cell holds a particle.
    """
    require_columns(atoms, ("x", "y", "z", "radius"), "furrow_profile")
    (x0, x1), (y0, y1) = map(float, x_range_m), map(float, y_range_m)
    x, y, z, rad = (atoms[c].to_numpy(dtype=float) for c in ("x", "y", "z", "radius"))
    m = (x >= x0) & (x < x1) & (y >= y0) & (y < y1)
    if cell_m is None:
        rr = rad[m] if m.any() else rad
        if len(rr) == 0:
            raise ValueError("furrow_profile: no particles to size the cells (give cell_m)")
        cell_m = 2.0 * float(rr.mean())
    if cell_m <= 0:
        raise ValueError(f"furrow_profile: cell_m must be > 0, got {cell_m}")
    nx, dx = _cells(x0, x1, cell_m)
    ny, dy = _cells(y0, y1, cell_m)
    yc = y0 + (np.arange(ny) + 0.5) * dy
    ix = np.minimum(((x[m] - x0) / dx).astype(np.int64), nx - 1)
    iy = np.minimum(((y[m] - y0) / dy).astype(np.int64), ny - 1)
    grid = np.full(nx * ny, -np.inf)
    np.maximum.at(grid, ix * ny + iy, z[m] + rad[m])
    grid = grid.reshape(nx, ny)
    filled = np.isfinite(grid)
    count = filled.sum(axis=0)
    total = np.where(filled, grid, 0.0).sum(axis=0)
    return yc, np.where(count > 0, total / np.maximum(count, 1), np.nan)


def mean_surface_m(
    atoms: pd.DataFrame,
    x_range_m: tuple[float, float],
    y_range_m: tuple[float, float],
    cell_m: float | None = None,
) -> float:
    """Mean surface height (m) over a rectangle of the bed: the mean of
    :func:`furrow_profile` over its y cells (each the mean of its columns' tops,
    max(z + radius)). NaN if no particle lies in the rectangle."""
    _, z = furrow_profile(atoms, x_range_m, y_range_m, cell_m=cell_m)
    return float(np.nanmean(z)) if np.isfinite(z).any() else float("nan")


def furrow_area_m2(y_m: np.ndarray, z_m: np.ndarray, z_ref_m: float | np.ndarray) -> float:
    """Furrow profile area (ucgul2020): area below the undisturbed surface, m^2.

    Integrates max(z_ref - z, 0) over y with the profile taken piecewise linear
    between samples (the trapezoid rule, with segments that cross z_ref split exactly
    at the crossing). Ridges above z_ref do not count. NaN samples are dropped (the
    line joins their neighbours).

    Args:
        y_m, z_m: shape (K,), profile positions and heights (m), any order.
        z_ref_m: reference surface height (m), scalar or shape (K,).
    """
    y, z = np.asarray(y_m, dtype=float), np.asarray(z_m, dtype=float)
    d = np.broadcast_to(np.asarray(z_ref_m, dtype=float), y.shape) - z  # depth
    ok = np.isfinite(y) & np.isfinite(d)
    y, d = y[ok], d[ok]
    if len(y) < 2:
        return 0.0
    order = np.argsort(y, kind="stable")
    y, d = y[order], d[order]
    h = np.diff(y)
    a, b = d[:-1], d[1:]
    both = (a >= 0) & (b >= 0)
    cross = (a * b) < 0
    area = np.sum(np.where(both, 0.5 * (a + b) * h, 0.0))
    # Positive part of a segment crossing zero: triangle of height p over h*p/(|a|+|b|).
    p = np.maximum(a, b)
    with np.errstate(invalid="ignore", divide="ignore"):
        tri = np.where(cross, 0.5 * h * p * p / (np.abs(a) + np.abs(b)), 0.0)
    return float(area + np.sum(tri))


def side_heave_m(
    after: pd.DataFrame,
    before: pd.DataFrame,
    x_range_m: tuple[float, float],
    y_range_m: tuple[float, float],
    cell_m: float,
) -> tuple[float, float]:
    """How far the surface rose in the outermost cell column on each side of ``y_range_m``
    (m; the low-y side first), between ``before`` and ``after``, averaged along x over
    ``x_range_m``. Taken beside a tool, next to the side walls: a rise there says the
    soil the tool pushes up reaches the walls, so they carry part of the load. NaN on a
    side whose column holds no particle in either table."""
    _, z1 = furrow_profile(after, x_range_m, y_range_m, cell_m=cell_m)
    _, z0 = furrow_profile(before, x_range_m, y_range_m, cell_m=cell_m)
    rise = z1 - z0
    return float(rise[0]), float(rise[-1])
