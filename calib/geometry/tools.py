"""The parametric soil tools and the lifting cylinder, built from the papers' dimensions.

Tool convention (every builder except :func:`lifting_cylinder`): the tool travels in +x,
its lowest point is at z = 0, its front-most point (leading edge) at x = 0, and it is
centred on y = 0, so a deck places it with a translation (``fix mesh/surface ... move x0
0 z0``). katinas2025's ripper elements come from its paper.yaml (Tables 1 and 3).
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import cache

import numpy as np

from calib.errors import GeometryError
from calib.geometry.mesh import Mesh, _grid, _loft, box, placed_as_tool
from calib.resources import cases_dir


def _libm(f, *args) -> np.ndarray:
    """``f`` (a function of :mod:`math`) element by element, as float. numpy's own
    transcendental functions may take CPU-dependent vector paths whose last bits differ
    from those elsewhere (seen here: tan and power under AVX-512; float64 sin and cos did
    in some numpy releases), and a mesh's bytes are in its runs' keys: the same case must
    render the same mesh on a new machine, or a store taken there reruns."""
    return np.vectorize(f, otypes=[float])(*args)


@cache
def katinas_elements() -> dict[str, tuple[str, float, float, float]]:
    """katinas2025 Table 1: element name -> (family, width_m, height_m, depth_m)."""
    import yaml

    rows = yaml.safe_load((cases_dir() / "katinas2025" / "paper.yaml").read_text())["elements_table1"]["rows"]
    return {r[0]: (r[1], r[2] / 1e3, r[3] / 1e3, r[4] / 1e3) for r in rows}


@cache
def katinas_projected_area_m2() -> dict[str, float]:
    """katinas2025 Table 3: element name -> frontal projected area (m^2)."""
    import yaml

    rows = yaml.safe_load((cases_dir() / "katinas2025" / "paper.yaml").read_text())["results_table3"]["rows"]
    return {r[0]: r[7] * 1e-6 for r in rows}


def lifting_cylinder(
    inner_diameter_m: float = 0.100,
    height_m: float = 0.12,
    bottom_gap_m: float = 0.0005,
    segments: int = 64,
) -> Mesh:
    """Open side surface of the angle-of-repose lifting cylinder: axis z, centred at
    x = y = 0, z from ``bottom_gap_m`` to ``bottom_gap_m + height_m``. Vertices lie
    on the inner radius (flat faces sit at r cos(pi/segments), 0.1 % less at 64);
    2 x ``segments`` triangles, normals outward (radially). Not tool-placed."""
    if inner_diameter_m <= 0 or height_m <= 0 or segments < 3:
        raise GeometryError("lifting_cylinder needs diameter > 0, height > 0, segments >= 3")
    t = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    ring = (
        np.column_stack([_libm(math.cos, t), _libm(math.sin, t), np.zeros(segments)]) * inner_diameter_m / 2
    )
    rings = np.stack([ring + [0, 0, bottom_gap_m], ring + [0, 0, bottom_gap_m + height_m]])
    return _loft(rings, name="cylinder")


def box_tool(width_m: float = 0.03, thickness_m: float = 0.01, height_m: float = 0.25) -> Mesh:
    """A vertical rectangular tine (closed box): ``width_m`` across the travel (y),
    ``thickness_m`` along it (x), ``height_m`` tall; tool-placed."""
    return placed_as_tool(box((-thickness_m, -width_m / 2, 0.0), (0.0, width_m / 2, height_m), "box_tool"))


def inclined_blade(width_m: float = 0.10, length_m: float = 0.35, rake_deg: float = 45.0) -> Mesh:
    """A flat blade (a crude mouldboard): cutting edge along y at the front bottom,
    rising backwards (-x) at ``rake_deg`` to the horizontal over ``length_m`` along
    its slope. An open surface of two triangles, normal facing the soil; tool-placed."""
    a = np.radians(rake_deg)
    xt, zt = -length_m * _libm(math.cos, a), length_m * _libm(math.sin, a)
    w = width_m / 2
    pts = np.array([[0, -w, 0], [0, w, 0], [xt, w, zt], [xt, -w, zt]], float)
    tri = np.array([[0, 1, 2], [0, 2, 3]])
    return placed_as_tool(Mesh(pts, tri, "blade"))


# kure2021 tine: the 45 deg reference wing is 80 mm long along its slope, 4 mm thick
TINE_REF_WING_LENGTH_M = 0.080
# wing type -> slope angle at the leading edge and at the top (deg)
TINE_WINGS_DEG = {0: (45.0, 45.0), 1: (60.0, 60.0), 2: (30.0, 30.0), 3: (20.0, 60.0)}


def tine(
    wing: int,
    shank_width_m: float = 0.02,
    shank_thickness_m: float = 0.012,
    height_m: float = 0.30,
    wing_width_m: float = 0.10,
    wing_projected_area_m2: float | None = None,
    wing_thickness_m: float = 0.004,
    segments: int = 16,
) -> Mesh:
    """kure2021 vertical tine with a changeable wing at its foot (closed solids).

    Shank: a box ``shank_width_m`` (y) x ``shank_thickness_m`` (x), top at z =
    ``height_m``. Wing: a plate ``wing_thickness_m`` thick and ``wing_width_m`` wide
    (y), leading edge (a chisel: the lower corner) at the bottom front, rising
    backwards (-x). ``wing``: 0 = straight 45 deg (reference), 1 = straight 60 deg,
    2 = straight 30 deg, 3 = circular arc whose slope goes from 20 deg at the edge
    to 60 deg at the top (``segments`` facets along it).

    Equal frontal area: a wing's frontal shadow is width x rise, so every wing gets
    the same rise h = ``wing_projected_area_m2 / wing_width_m``; by default that of
    the 45 deg reference wing of length 80 mm: h = 0.080 sin45 + t cos45 = 59.4 mm,
    A = 5.94e-3 m^2 at 100 mm width. Slope lengths L = (h - t cos a)/sin a: 45 deg
    80.0 mm, 60 deg 66.3 mm, 30 deg 111.9 mm; curved arc radius (h - t cos60) /
    (cos20 - cos60) = 130.5 mm, length 91.1 mm. The shank stands on the top end of
    the wing (embedded half the plate thickness) and its shadow is inside the
    wing's up to h, so the whole tool's frontal area is the same for all four too.
    """
    if wing not in TINE_WINGS_DEG:
        raise GeometryError(f"tine: wing must be 0, 1, 2 or 3, got {wing}")
    t = wing_thickness_m
    default_rise = TINE_REF_WING_LENGTH_M * math.sin(math.pi / 4) + t * math.cos(math.pi / 4)
    rise = default_rise if wing_projected_area_m2 is None else wing_projected_area_m2 / wing_width_m
    if rise <= 2 * t or rise >= height_m - 0.01:
        raise GeometryError(f"tine: wing rise {rise:.4g} m does not fit a {height_m} m tine")
    a0, a1 = (math.radians(v) for v in TINE_WINGS_DEG[wing])
    straight = a0 == a1
    # size: slope length (straight) or arc radius, so the upper top edge is at `rise`
    size = (rise - t * math.cos(a1)) / (math.sin(a0) if straight else math.cos(a0) - math.cos(a1))

    def profile(sig: np.ndarray, off: float) -> np.ndarray:
        """(len(sig), 2) x-z points at fraction sig of the wing, offset normally."""
        phi = a0 + (a1 - a0) * sig
        if straight:
            base = size * sig[:, None] * np.array([-math.cos(a0), math.sin(a0)])
        else:
            base = size * np.column_stack(
                [math.sin(a0) - _libm(math.sin, phi), math.cos(a0) - _libm(math.cos, phi)]
            )
        return base + off * np.column_stack([_libm(math.sin, phi), _libm(math.cos, phi)])

    sig = np.linspace(0, 1, 2 if straight else segments + 1)
    fine = np.linspace(0, 1, 4001)
    sig_b = fine[np.argmax(profile(fine, t)[:, 0] <= 0)]  # chisel: upper face starts behind x=0
    lower, upper = profile(sig, 0.0), profile(sig_b + (1 - sig_b) * sig, t)

    def at_y(xz: np.ndarray, y: float) -> np.ndarray:
        return np.column_stack([xz[:, 0], np.full(len(xz), y), xz[:, 1]])

    hw = wing_width_m / 2  # rings: lower -y, lower +y, upper +y, upper -y
    rings = np.stack([at_y(lower, -hw), at_y(lower, hw), at_y(upper, hw), at_y(upper, -hw)], 1)
    plate = _loft(rings, "fan", "fan", "wing")
    top_lo, top_up = lower[-1], upper[-1]
    xc = 0.5 * (top_lo[0] + top_up[0])
    z0 = 0.5 * (top_lo[1] + top_up[1])  # half the top end face sits inside the shank
    shank = box(
        (xc - shank_thickness_m / 2, -shank_width_m / 2, z0),
        (xc + shank_thickness_m / 2, shank_width_m / 2, height_m),
    )
    return replace(placed_as_tool(plate.merged(shank)), name=f"tine_wing{wing}")


# family -> (superellipse exponent, height fraction of the widest point, nose length
# as a fraction of the depth); the exponent fixes area / (width x height)
RIPPER_FAMILIES: dict[str, tuple[float, float, float]] = {
    "original": (4.0, 0.50, 0.35),  # box-like, blunt: fill 0.927
    "delta": (2.6, 0.35, 0.80),  # drop, widest low: fill 0.854
    "oval": (2.0, 0.50, 0.80),  # ellipse: fill 0.785
    "nabla": (2.6, 0.65, 0.80),  # upside-down drop, widest high: fill 0.854
}


def _fill(p: float) -> float:
    """Area of the superellipse |y|^p + |z|^p <= 1 over that of its bounding box."""
    return math.gamma(1 + 1 / p) ** 2 / math.gamma(1 + 2 / p)


def _exponent_for_fill(fill: float) -> float:
    """Superellipse exponent p in [1, 40] with the given fill ratio (bisection)."""
    if not _fill(1.0) < fill < _fill(40.0):
        raise GeometryError(f"frontal area / (width x height) = {fill:.3f} is not in (0.5, 0.98)")
    lo, hi = 1.0, 40.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _fill(mid) < fill else (lo, mid)
    return 0.5 * (lo + hi)


def ripper(
    width_m: float,
    height_m: float,
    depth_m: float,
    family: str,
    holder_size_m: float = 0.020,
    holder_length_m: float = 0.30,
    segments: int = 24,
    frontal_area_m2: float | None = None,
    holder: bool = True,
) -> Mesh:
    """katinas2025 ripper: a vertical square holder with a bulbous-bow element at
    its foot, in front of it (closed solids).

    Element: max width ``width_m`` (y), height ``height_m`` (z), length ``depth_m``
    (x). Its cross-section (y-z) is a superellipse |y/a|^p + |s|^p = 1 whose upper
    and lower halves are stretched so the widest point sits at a family-dependent
    height: 'original' (p = 4, box-like, blunt short nose), 'delta' (widest at 35 %
    of the height), 'oval' (ellipse, widest mid-height), 'nabla' (widest at 65 %).
    Along x the sections shrink towards a rounded nose (elliptic profile over the
    first 35 % of the depth for 'original', 80 % otherwise) and end in a flat rear.
    The frontal area is fill(p) x width x height: with the family defaults fill is
    0.927 / 0.854 / 0.785 / 0.854, within 9 % of katinas2025 Table 3 (original 0.6 %,
    oval <= 3 %, delta and nabla 3-9 %); if ``frontal_area_m2`` is given p is chosen to match it
    (:func:`ripper_element` does this with Table 3), which the mesh then reproduces
    to ~0.5 %. Ring: 2 x ``segments`` points (rounded up to a multiple of 4).

    Holder: the 20 x 20 mm square tube is modelled as a closed box (its outer
    surface: sand meets only that), z from 0 to
    ``holder_length_m``, its front face 1 mm inside the element's flat rear.
    ``holder=False`` returns the element alone.
    """
    if family not in RIPPER_FAMILIES:
        raise GeometryError(f"ripper: unknown family '{family}'; use one of {sorted(RIPPER_FAMILIES)}")
    if min(width_m, height_m, depth_m) <= 0:
        raise GeometryError("ripper: width, height and depth must be > 0")
    p, zeta, nose = RIPPER_FAMILIES[family]
    if frontal_area_m2 is not None:
        p = _exponent_for_fill(frontal_area_m2 / (width_m * height_m))
    n = 4 * math.ceil(2 * segments / 4)  # multiple of 4: the extreme points are vertices
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    c, s = _libm(math.cos, t), _libm(math.sin, t)
    # polar form: even spacing at corners
    rad = _libm(math.pow, _libm(math.pow, np.abs(c), p) + _libm(math.pow, np.abs(s), p), -1 / p)
    y, u = 0.5 * width_m * rad * c, rad * s
    zm = zeta * height_m
    z = np.where(u < 0, zm * (1 + u), zm + u * (height_m - zm))
    k = max(4, segments // 2)
    theta = 0.5 * np.pi * np.arange(1, k + 1) / k  # cosine spacing: fine near the nose
    xi, scale = list(nose * (1 - _libm(math.cos, theta))), list(_libm(math.sin, theta))
    if nose < 1:
        xi, scale = xi + [1.0], scale + [1.0]
    fs = np.array(scale)[:, None]
    xs = np.repeat(-np.array(xi)[:, None] * depth_m, n, axis=1)
    rings = np.stack([xs, fs * y, zm + fs * (z - zm)], -1)
    element = _loft(rings, start=np.array([0.0, 0.0, zm]), end="centre", name="element")
    if holder:
        hs, xr = holder_size_m, -depth_m + 0.001
        element = element.merged(box((xr - hs, -hs / 2, 0.0), (xr, hs / 2, holder_length_m)))
    return replace(element, name=f"ripper_{family}")


def ripper_element(name: str, **kw) -> Mesh:
    """The ripper with katinas2025 element ``name`` (a key of :func:`katinas_elements`),
    its frontal area matched to Table 3; ``kw`` go to :func:`ripper`."""
    elements = katinas_elements()
    if name not in elements:
        raise GeometryError(f"unknown ripper element '{name}'; valid names: {', '.join(elements)}")
    family, w, h, d = elements[name]
    kw.setdefault("frontal_area_m2", katinas_projected_area_m2()[name])
    return replace(ripper(w, h, d, family, **kw), name=f"ripper_{name}")


def mouldboard(
    width_m: float = 0.508,
    depth_capacity_m: float = 0.30,
    segments: int = 16,
    share_angle_deg: float = 25.0,
    edge_angle_deg: float = 40.0,
    top_lift_deg: float = 75.0,
    top_edge_angle_deg: float = 50.0,
) -> Mesh:
    """ucgul2020-style mouldboard plough body: an open, consistently oriented
    surface (normals face the soil) made of three welded parts.

    * Share + mouldboard: a cylindroid, i.e. horizontal straight generatrices swept
      along a directrix in the landside plane y = -W/2. The directrix is a straight
      share of slope length 0.25 W at ``share_angle_deg`` (25 deg) then a circular
      arc whose slope rises to ``top_lift_deg`` (75 deg) at the top height 1.3 x
      ``depth_capacity_m``. In plan each generatrix runs back from the landside to
      +y at ``edge_angle_deg`` (40 deg) to the travel direction at the share (the
      oblique cutting edge, spanning y in [-W/2, W/2]), twisting to
      ``top_edge_angle_deg`` (50 deg) at the top while the span grows to 1.3 W, so
      the furrow slice is lifted and turned over to +y.
    * Share underside: a flat strip at z = 0 behind the cutting edge (a wedge).
    * Landside: a vertical plate in y = -W/2 under the directrix, 35 % of the body
      height tall, extending 0.3 W behind where the directrix reaches that height.

    ``segments`` (s) divisions across and along the mouldboard: 2 s (s + 3) + 6 s
    + ~20 triangles (721 at 16, with facets ~ 3-4 cm across at W = 0.508 m).
    Placed: share point (landside end of the cutting edge) at x = 0, z = 0; the
    cutting edge is centred on y = 0 (the upper wing overhangs to +y).
    """
    if not 0.1 <= width_m <= 2.0:
        raise GeometryError(f"mouldboard: width_m ({width_m:g}) must be within 0.1-2 m", "width_m")
    if depth_capacity_m <= 0 or segments < 2:
        raise GeometryError("mouldboard: need depth_capacity_m > 0 and segments >= 2")
    if top_lift_deg <= share_angle_deg + 5.0:
        raise GeometryError(
            f"mouldboard: top_lift_deg ({top_lift_deg:g}) must be more than 5 deg steeper than "
            f"share_angle_deg ({share_angle_deg:g}): the mouldboard curves up from the share"
        )
    w, b0, b1 = width_m, math.radians(share_angle_deg), math.radians(top_lift_deg)
    g0, g1 = math.radians(edge_angle_deg), math.radians(top_edge_angle_deg)
    chord, top = 0.25 * w, 1.3 * depth_capacity_m
    radius = (top - chord * math.sin(b0)) / (math.cos(b0) - math.cos(b1))
    n_share = 3
    s = np.linspace(0, chord, n_share + 1)
    phi = np.linspace(b0, b1, segments + 1)[1:]
    tau = np.concatenate([np.zeros(n_share + 1), (phi - b0) / (b1 - b0)])  # 0 on the share
    dx = np.concatenate(
        [-s * math.cos(b0), -s[-1] * math.cos(b0) - radius * (_libm(math.sin, phi) - math.sin(b0))]
    )
    dz = np.concatenate(
        [s * math.sin(b0), s[-1] * math.sin(b0) + radius * (math.cos(b0) - _libm(math.cos, phi))]
    )
    gam = g0 + (g1 - g0) * tau**2
    span = w * (1 + 0.3 * tau**2)
    uu = np.linspace(0, 1, segments + 1)
    # surface point (row k along the directrix, column j along the generatrix)
    along = uu[None, :] * span[:, None]
    surf = np.stack(
        [
            dx[:, None] - along / _libm(math.tan, gam)[:, None],
            -w / 2 + along,
            np.broadcast_to(dz[:, None], along.shape),
        ],
        -1,
    )

    parts = [Mesh(surf.reshape(-1, 3), _grid(surf))]  # normals face the soil
    under = surf[0][None, :, :] + np.stack([dx[: n_share + 1], 0 * s, 0 * s], -1)[:, None, :]
    parts.append(Mesh(under.reshape(-1, 3), _grid(under)[:, ::-1]))  # faces down
    # landside: bottom row z = 0 and top row on the directrix, then a rear rectangle
    k_ls = int(np.argmin(np.abs(dz - 0.35 * top)))
    top_row = np.column_stack([dx[: k_ls + 1], np.full(k_ls + 1, -w / 2), dz[: k_ls + 1]])
    top_row = np.vstack([top_row, top_row[-1] - [0.3 * w, 0, 0]])
    side = np.stack([top_row * [1, 1, 0], top_row])  # its first cell collapses: welded away
    parts.append(Mesh(side.reshape(-1, 3), _grid(side)[:, ::-1]))  # faces -y
    return replace(parts[0].merged(parts[1]).merged(parts[2]).welded(), name="mouldboard")
