"""Triangle meshes and ASCII STL input/output for LIGGGHTS.

All lengths are SI metres, areas m^2. Triangles are consistently oriented; closed solids
have outward normals. Parts of a mesh that touch each other overlap slightly instead of
sharing vertices, so every edge stays manifold (LIGGGHTS allows at most 5 edge
neighbours per triangle).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import meshio
import numpy as np

from calib.errors import GeometryError

MAX_EXTENT_M = 20.0  # larger bounding boxes are almost surely mm files


@dataclass(frozen=True, eq=False)
class Mesh:
    """An immutable triangle mesh.

    ``points`` is (N, 3) float in metres; ``triangles`` is (M, 3) int indices into
    ``points``, counter-clockwise seen from the side the normal points to.
    """

    points: np.ndarray
    triangles: np.ndarray
    name: str = "mesh"

    def __post_init__(self) -> None:
        pts = np.array(self.points, dtype=float).reshape(-1, 3)
        tri = np.array(self.triangles, dtype=np.int64).reshape(-1, 3)
        if tri.size and (tri.min() < 0 or tri.max() >= len(pts)):
            raise GeometryError(f"mesh '{self.name}': triangle index out of range")
        pts.setflags(write=False)  # frozen means the arrays too
        tri.setflags(write=False)
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "triangles", tri)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(min xyz, max xyz), each (3,), over the points the triangles use."""
        if len(self.triangles) == 0:
            raise GeometryError(f"mesh '{self.name}' has no triangles")
        used = self.points[np.unique(self.triangles)]
        return used.min(axis=0), used.max(axis=0)

    def translated(self, dx: float, dy: float, dz: float) -> Mesh:
        """Copy moved by (dx, dy, dz) metres."""
        return Mesh(self.points + np.array([dx, dy, dz]), self.triangles, self.name)

    def rotated(self, rx_deg: float, ry_deg: float, rz_deg: float) -> Mesh:
        """Copy rotated about the origin: first about x, then y, then z (degrees,
        right-handed). A rotation keeps the triangles' orientation."""
        ax, ay, az = (math.radians(a) for a in (rx_deg, ry_deg, rz_deg))
        cx, sx, cy, sy, cz, sz = (
            math.cos(ax),
            math.sin(ax),
            math.cos(ay),
            math.sin(ay),
            math.cos(az),
            math.sin(az),
        )
        Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
        return Mesh(self.points @ (Rz @ Ry @ Rx).T, self.triangles, self.name)

    def scaled(self, factor: float) -> Mesh:
        """Copy scaled about the origin by ``factor`` > 0 (0.001 turns mm into m)."""
        if not (math.isfinite(factor) and factor > 0):
            raise GeometryError(f"scale factor must be a positive number, got {factor}")
        return Mesh(self.points * factor, self.triangles, self.name)

    def merged(self, other: Mesh) -> Mesh:
        """Both meshes in one (no welding); keeps this mesh's name."""
        tris = np.vstack([self.triangles, other.triangles + len(self.points)])
        return Mesh(np.vstack([self.points, other.points]), tris, self.name)

    def welded(self, tol: float = 1e-9) -> Mesh:
        """Copy with points closer than ``tol`` metres merged (as LIGGGHTS does) and
        triangles that collapse dropped."""
        keys = np.round(self.points / tol).astype(np.int64)
        _, first, inv = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        tri = inv.reshape(-1)[self.triangles]
        ok = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
        return Mesh(self.points[first], tri[ok], self.name)

    def edge_neighbours(self) -> np.ndarray:
        """(M,) for each triangle of the welded mesh, the triangles that share an edge with
        it (3 on a closed manifold surface; an edge shared by k triangles gives each k - 1)."""
        t = self.welded().triangles
        edges = np.sort(np.stack([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]], axis=1), axis=2)  # (M, 3, 2)
        _, inv, counts = np.unique(edges.reshape(-1, 2), axis=0, return_inverse=True, return_counts=True)
        return (counts[inv.reshape(-1)].reshape(-1, 3) - 1).sum(axis=1)

    def area_vectors(self) -> np.ndarray:
        """(M, 3) normal vectors whose length is the triangle area (m^2)."""
        c = self.points[self.triangles]
        return 0.5 * np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])

    def area(self) -> float:
        """Total surface area (m^2)."""
        return float(np.linalg.norm(self.area_vectors(), axis=1).sum())

    def volume(self) -> float:
        """Signed enclosed volume (m^3); > 0 for a closed mesh with outward normals."""
        c = self.points[self.triangles]
        return float(np.einsum("ij,ij->i", c[:, 0], np.cross(c[:, 1], c[:, 2])).sum() / 6)

    def is_closed(self) -> bool:
        """True if, after welding, every edge joins exactly two consistently oriented
        triangles (a watertight, oriented surface)."""
        t = self.welded().triangles
        directed = np.vstack([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
        if len(np.unique(directed, axis=0)) != len(directed):
            return False  # an edge used twice in the same direction
        _, counts = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
        return bool(np.all(counts == 2))

    def projected_area(self, axis: int = 0, resolution: int = 1024) -> float:
        """Area (m^2) of the mesh's shadow on the plane normal to ``axis`` (0 = x:
        frontal area for a tool travelling in +x).

        Computed by rasterising: the triangles are projected, and the centres of a
        grid with ``resolution`` cells across the longer side of the shadow are
        tested for cover. Unlike summing |n.axis|/2 this is right for open and
        non-convex meshes and counts overlapping parts once; the error is about
        (perimeter x cell size)/2 at worst, typically < 0.5 % at 1024.
        """
        if axis not in (0, 1, 2):
            raise GeometryError(f"axis must be 0, 1 or 2, got {axis}")
        keep = [a for a in range(3) if a != axis]
        c = self.points[self.triangles][:, :, keep]  # (M, 3, 2)
        lo, hi = c.reshape(-1, 2).min(0), c.reshape(-1, 2).max(0)
        h = float((hi - lo).max()) / resolution
        if h <= 0:
            return 0.0
        n = np.ceil((hi - lo) / h).astype(int) + 1
        cover = np.zeros(n, dtype=bool)
        for tri in c:
            (x0, y0), (x1, y1), (x2, y2) = tri
            det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
            if abs(det) < 1e-30:
                continue  # edge-on triangle casts no shadow
            i0, j0 = np.floor((tri.min(0) - lo) / h).astype(int)
            i1, j1 = np.ceil((tri.max(0) - lo) / h).astype(int)
            gx = lo[0] + (np.arange(i0, i1 + 1) + 0.5) * h
            gy = lo[1] + (np.arange(j0, j1 + 1) + 0.5) * h
            px, py = np.meshgrid(gx, gy, indexing="ij")
            # barycentric coordinates; a tiny tolerance avoids cracks between triangles
            b1 = ((px - x0) * (y2 - y0) - (x2 - x0) * (py - y0)) / det
            b2 = ((x1 - x0) * (py - y0) - (px - x0) * (y1 - y0)) / det
            inside = (b1 >= -1e-9) & (b2 >= -1e-9) & (b1 + b2 <= 1 + 1e-9)
            cover[i0 : i1 + 1, j0 : j1 + 1] |= inside[: n[0] - i0, : n[1] - j0]
        return float(cover.sum() * h * h)


# ----------------------------------------------------------------------------- STL I/O


def write_stl(mesh: Mesh, path: str | Path) -> Path:
    """Write ``mesh`` as an ASCII STL (what LIGGGHTS reads) via meshio; creates the
    parent directories. ``path`` must end in .stl (LIGGGHTS picks the reader by the
    extension). Returns the path."""
    path = Path(path)
    if path.suffix not in (".stl", ".STL"):
        raise GeometryError(f"{path}: LIGGGHTS needs the extension .stl for STL meshes")
    if len(mesh.triangles) == 0:
        raise GeometryError(f"mesh '{mesh.name}' has no triangles; nothing to write")
    if not np.all(np.isfinite(mesh.points)):
        raise GeometryError(f"mesh '{mesh.name}' has non-finite coordinates")
    av = mesh.area_vectors()
    norm = np.linalg.norm(av, axis=1, keepdims=True)
    # meshio would divide by zero on degenerate triangles and write 'nan' normals
    normals = np.divide(av, norm, out=np.zeros_like(av), where=norm > 0)
    out = meshio.Mesh(mesh.points, [("triangle", mesh.triangles)], cell_data={"facet_normals": [normals]})
    path.parent.mkdir(parents=True, exist_ok=True)
    meshio.write(path, out, file_format="stl", binary=False)
    return path


def _looks_like_stl(path: Path) -> bool:
    """Binary STL if the size matches the triangle count (meshio's own test),
    otherwise ASCII, which must begin with 'solid'."""
    size = path.stat().st_size
    with path.open("rb") as fh:
        head = fh.read(84)
    if size >= 84 and 84 + 50 * int.from_bytes(head[80:84], "little") == size:
        return True
    return head.lstrip().lower().startswith(b"solid")


#: the most triangles LIGGGHTS lets share an edge with one triangle (tri_mesh.h)
LIGGGHTS_MAX_NEIGHBOURS = 5
#: past this a mesh's extent, squared, overflows: refused before any area is computed
OVERFLOW_EXTENT_M = 1e100


def load_stl(path: str | Path, scale: float = 1.0) -> Mesh:
    """Read a user STL (ASCII or binary) and multiply its coordinates by ``scale``
    (0.001 for a file in millimetres). Degenerate (zero-area) triangles are dropped
    with a warning. Raises GeometryError, naming the file and the likely fix, for a
    missing, unreadable, empty, non-finite, fully degenerate or implausibly large
    (> 20 m across, i.e. probably mm) mesh."""
    path = Path(path)
    if not (math.isfinite(scale) and scale > 0):
        raise GeometryError(f"{path}: scale must be a positive number, got {scale}")
    if not path.is_file():
        if path.is_dir():
            what = "is a directory, not a file"
        elif path.exists():  # a device or a pipe: nothing a mesh is read from
            what = "is not a regular file (a device or a pipe)"
        else:
            what = "does not exist"
        raise GeometryError(f"{path}: STL file {what}; check the path")
    export = "export the geometry from CAD as STL (ASCII or binary)"
    if path.stat().st_size == 0:
        raise GeometryError(f"{path}: file is empty; {export}")
    if not _looks_like_stl(path):
        raise GeometryError(
            f"{path}: not an STL file (no 'solid' header and not a valid binary STL); {export}"
        )
    try:
        with np.errstate(over="ignore"):  # meshio's binary-size probe overflows on ASCII
            raw = meshio.read(path, file_format="stl")
    except (Exception, SystemExit) as exc:  # meshio raises many types on garbage, and exits on some
        why = "a facet or its header is malformed" if isinstance(exc, SystemExit) else str(exc)
        raise GeometryError(f"{path}: cannot read as STL ({why}); {export}") from None
    tri = raw.cells_dict.get("triangle") if raw.cells else None
    if tri is None or len(tri) == 0:
        raise GeometryError(f"{path}: STL contains no triangles (empty solid); {export}")
    pts = np.asarray(raw.points, dtype=float).reshape(-1, 3) * scale
    bad = ~np.all(np.isfinite(pts), axis=1)
    if bad.any():
        raise GeometryError(
            f"{path}: {int(bad.sum())} vertices have non-finite (nan/inf) coordinates;"
            f" repair the mesh and {export}"
        )
    # a mesh of astronomical size first: the zero-area test squares its extent (and would
    # overflow); the size check proper is made on the triangles kept, below
    if (extent := float(np.ptp(pts[np.unique(tri)], axis=0).max())) > OVERFLOW_EXTENT_M:
        hint = scale_hint(extent, scale, MAX_EXTENT_M)
        raise GeometryError(f"{path}: bounding box is {extent:.4g} m across (scale={scale}); {hint}")
    mesh = Mesh(pts, tri, path.stem)
    areas = np.linalg.norm(mesh.area_vectors(), axis=1)
    good = areas > 1e-14 * max(1.0, float(np.ptp(pts, axis=0).max()) ** 2)
    if not good.any():
        raise GeometryError(f"{path}: all {len(tri)} triangles have zero area; {export}")
    if not good.all():
        warnings.warn(f"{path}: dropped {int((~good).sum())} zero-area triangles", stacklevel=2)
        mesh = Mesh(pts, tri[good], path.stem)
    lo, hi = mesh.bounds()
    extent = float((hi - lo).max())
    if extent > MAX_EXTENT_M:
        hint = scale_hint(extent, scale, MAX_EXTENT_M)
        raise GeometryError(f"{path}: bounding box is {extent:.4g} m across (scale={scale}); {hint}")
    welded = mesh.welded().triangles
    if (twice := len(welded) - len(np.unique(np.sort(welded, axis=1), axis=0))) > 0:
        raise GeometryError(
            f"{path}: {twice} triangle(s) repeat another's three corners (duplicate facets), which "
            f"LIGGGHTS refuses ('elements ... are duplicate'); remove them and {export}"
        )
    # LIGGGHTS's TriMesh (SurfaceMesh<3,5>) stops at import on an element of more than five
    # neighbours: a pass would fail only after its bed was poured
    neighbours = mesh.edge_neighbours()
    if len(neighbours) and neighbours.max() > LIGGGHTS_MAX_NEIGHBOURS:
        many = int((neighbours > LIGGGHTS_MAX_NEIGHBOURS).sum())
        raise GeometryError(
            f"{path}: {many} triangle(s) share edges with more than {LIGGGHTS_MAX_NEIGHBOURS} others "
            f"(up to {int(neighbours.max())}: an edge joins more than two faces), which LIGGGHTS refuses "
            "('mesh elements have more than 5 neighbors'); repair the mesh so that each edge joins two "
            f"triangles and {export}"
        )
    return mesh


def scale_hint(extent_m: float, scale: float, limit_m: float) -> str:
    """What to do about a mesh ``extent_m`` (m) across at ``scale``, beyond the ``limit_m``
    it should fit: ask about a scale that made a metre file large, else suggest mm."""
    raw = extent_m / scale  # the file's own numbers, as if in metres
    if scale != 1 and raw <= limit_m:
        return f"read as metres (scale: 1) it is {raw:.4g} m across: is the scale meant?"
    if raw / 1000 <= limit_m:
        return "the file is probably in millimetres: use scale: 0.001"
    return f"even in millimetres it is {raw / 1000:.4g} m across: check the file's units"


def check_fits(mesh: Mesh, box_lo, box_hi, label: str) -> None:
    """Raise GeometryError if ``mesh`` leaves the simulation box [box_lo, box_hi]
    (each (3,), metres); LIGGGHTS requires meshes to stay inside the box. ``mesh``
    must already be placed where the deck puts it (and, for a moving tool, checked
    at both ends of its travel)."""
    lo, hi = mesh.bounds()
    blo, bhi = np.asarray(box_lo, dtype=float), np.asarray(box_hi, dtype=float)
    problems = [f"{a}min {v:.6g} < box {b:.6g}" for a, v, b in zip("xyz", lo, blo, strict=True) if v < b]
    problems += [f"{a}max {v:.6g} > box {b:.6g}" for a, v, b in zip("xyz", hi, bhi, strict=True) if v > b]
    if problems:
        raise GeometryError(
            f"{label}: mesh '{mesh.name}' leaves the simulation box ({'; '.join(problems)});"
            " enlarge the box or move the tool"
        )


# ----------------------------------------------------------------------------- builders


def _loft(rings: np.ndarray, start=None, end=None, name: str = "mesh") -> Mesh:
    """Skin a sequence of closed rings, (K, n, 3), with quads split in two.

    ``start``/``end`` close the first/last ring: None (open), "fan" (fan from ring
    vertex 0; convex rings only), "centre" (fan from the ring centroid) or a (3,)
    point (apex, e.g. a rounded nose). Closed results are flipped if needed so the
    normals point outward.
    """
    k, n, _ = rings.shape
    pts = [rings.reshape(-1, 3)]
    i, j = np.meshgrid(np.arange(k - 1), np.arange(n), indexing="ij")
    a, b = i * n + j, i * n + (j + 1) % n
    c, d = b + n, a + n
    tris = [np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)]
    npts = k * n
    for ring, cap, flip in ((0, start, True), (k - 1, end, False)):
        if cap is None:
            continue
        r = ring * n + np.arange(n)
        if isinstance(cap, str) and cap == "fan":
            fan = np.stack([np.full(n - 2, r[0]), r[1:-1], r[2:]], -1)
        else:
            p = rings[ring].mean(axis=0) if isinstance(cap, str) else np.asarray(cap, float)
            pts.append(p.reshape(1, 3))
            fan = np.stack([np.full(n, npts), r, np.roll(r, -1)], -1)
            npts += 1
        tris.append(fan[:, ::-1] if flip else fan)  # start cap faces backwards
    mesh = Mesh(np.vstack(pts), np.vstack(tris), name)
    if start is not None and end is not None and mesh.volume() < 0:
        mesh = Mesh(mesh.points, mesh.triangles[:, ::-1], name)
    return mesh


def box(lo, hi, name: str = "box") -> Mesh:
    """Closed axis-aligned box from corner ``lo`` to ``hi`` ((3,) metres), 12 triangles."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    ring = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
    rings = np.array([[[x, y, z] for x, y in ring] for z in (z0, z1)], dtype=float)
    return _loft(rings, "fan", "fan", name)


def _grid(p: np.ndarray) -> np.ndarray:
    """(2 (R-1)(C-1), 3) triangles over a (R, C, 3) point grid numbered row-major,
    normals along (column direction) x (row direction)."""
    r, c = p.shape[:2]
    i, j = np.meshgrid(np.arange(r - 1), np.arange(c - 1), indexing="ij")
    a = (i * c + j).reshape(-1)
    return np.vstack([np.stack([a, a + 1, a + c + 1], -1), np.stack([a, a + c + 1, a + c], -1)])


def placed_as_tool(mesh: Mesh) -> Mesh:
    """Apply the tool convention: front-most point (max x) at x = 0, lowest point at
    z = 0, centred on y = 0. Every built tool and every user STL goes through this."""
    lo, hi = mesh.bounds()
    return mesh.translated(-hi[0], -0.5 * (lo[1] + hi[1]), -lo[2])
