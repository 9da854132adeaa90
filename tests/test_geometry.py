"""Unit tests of calib.geometry: meshes, STL I/O and the parametric tools."""

from __future__ import annotations

import math
import re

import meshio
import numpy as np
import pytest

from calib.errors import GeometryError
from calib.geometry import (
    Mesh,
    box,
    check_fits,
    katinas_elements,
    katinas_projected_area_m2,
    lifting_cylinder,
    load_stl,
    mouldboard,
    ripper,
    ripper_element,
    tine,
    write_stl,
)


def edge_stats(mesh: Mesh) -> tuple[int, bool]:
    """(max triangles on one edge, no directed edge repeated) after welding."""
    t = mesh.welded().triangles
    directed = np.vstack([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    _, counts = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    return int(counts.max()), len(np.unique(directed, axis=0)) == len(directed)


def extent(mesh: Mesh) -> np.ndarray:
    lo, hi = mesh.bounds()
    return hi - lo


# ----------------------------------------------------------------------------- Mesh


def test_box_area_volume_projection_and_transforms():
    b = box((0, 0, 0), (1.0, 2.0, 3.0))
    assert len(b.triangles) == 12 and b.is_closed()
    assert b.area() == pytest.approx(2 * (2 + 3 + 6))
    assert b.volume() == pytest.approx(6.0)  # outward normals
    assert b.projected_area(0) == pytest.approx(6.0, rel=0.01)
    assert b.projected_area(2) == pytest.approx(2.0, rel=0.01)
    lo, hi = b.translated(1, -1, 0.5).scaled(2).bounds()
    assert np.allclose(lo, [2, -2, 1]) and np.allclose(hi, [4, 2, 7])
    m = b.merged(b.translated(5, 0, 0))
    assert len(m.triangles) == 24 and len(m.points) == 2 * len(b.points)
    assert m.projected_area(2) == pytest.approx(4.0, rel=0.01)


def test_projected_area_counts_overlap_once():
    a = box((0, 0, 0), (1, 1, 1))
    assert a.merged(a.translated(0.5, 0, 0)).projected_area(0) == pytest.approx(1.0, rel=0.01)
    assert a.merged(a.translated(0, 0.5, 0)).projected_area(0) == pytest.approx(1.5, rel=0.01)


def test_mesh_is_immutable_and_validated():
    b = box((0, 0, 0), (1, 1, 1))
    with pytest.raises(ValueError):
        b.points[0, 0] = 5.0
    with pytest.raises(GeometryError, match="out of range"):
        Mesh(np.zeros((3, 3)), [[0, 1, 3]])
    with pytest.raises(GeometryError):
        b.scaled(-1.0)
    with pytest.raises(GeometryError, match="no triangles"):
        Mesh(np.zeros((3, 3)), np.zeros((0, 3), int)).bounds()


# ----------------------------------------------------------------------------- STL I/O


def test_round_trip_ascii(tmp_path):
    m = tine(3)
    path = write_stl(m, tmp_path / "sub" / "dir" / "tine.stl")  # creates parents
    text = path.read_text()
    assert text.startswith("solid") and text.rstrip().endswith("endsolid")
    assert text.count("facet normal") == len(m.triangles) == text.count("endfacet")
    assert text.count("vertex") == 3 * len(m.triangles) and "nan" not in text
    back = load_stl(path)
    assert len(back.triangles) == len(m.triangles)
    for a, b in zip(back.bounds(), m.bounds(), strict=True):
        assert np.allclose(a, b, atol=1e-12)
    assert back.area() == pytest.approx(m.area(), rel=1e-9)
    assert back.volume() == pytest.approx(m.volume(), rel=1e-9)  # orientation kept
    assert back.name == "tine"
    with np.errstate(over="ignore"):  # meshio's binary probe overflows on ASCII files
        raw = meshio.read(path)  # meshio itself reads what it wrote
    assert len(raw.cells_dict["triangle"]) == len(m.triangles)


def test_load_binary_stl(tmp_path):
    m = lifting_cylinder()
    path = tmp_path / "cyl.stl"
    meshio.write(path, meshio.Mesh(m.points, [("triangle", m.triangles)]), file_format="stl", binary=True)
    back = load_stl(path)
    assert len(back.triangles) == len(m.triangles)
    assert np.allclose(back.bounds()[1], m.bounds()[1], atol=1e-6)  # float32 in binary


def test_write_stl_refuses_other_extension(tmp_path):
    with pytest.raises(GeometryError, match=r"\.stl"):
        write_stl(box((0, 0, 0), (1, 1, 1)), tmp_path / "box.txt")


def test_load_missing_file(tmp_path):
    path = tmp_path / "nope.stl"
    with pytest.raises(GeometryError, match="check the path") as err:
        load_stl(path)
    assert str(path) in str(err.value)


def test_a_mesh_of_astronomical_size_is_refused_by_its_extent_not_an_overflow(tmp_path):
    path = tmp_path / "huge.stl"
    facet = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e160 0 0\nvertex 0 1e160 0\nendloop\nendfacet\n"
    path.write_text(f"solid huge\n{facet}endsolid huge\n")
    with pytest.raises(GeometryError, match=r"bounding box is 1e\+160 m across"):
        load_stl(path)


@pytest.mark.parametrize(
    "content",
    [b"hello world\nthis is not a mesh\n", bytes(range(256)) * 3, b"1 2 3\n4 5 6\n7 8 9\n10 11 12\n", b""],
)
def test_load_garbage(tmp_path, content):
    path = tmp_path / "garbage.stl"
    path.write_bytes(content)
    with pytest.raises(GeometryError, match="export") as err:
        load_stl(path)
    assert "garbage.stl" in str(err.value)


def test_load_garbage_after_solid_header(tmp_path):
    path = tmp_path / "bad.stl"
    path.write_text("solid x\nfacet normal 0 0 1\n outer loop\n  vertex a b c\n")
    with pytest.raises(GeometryError, match="bad.stl"):
        load_stl(path)


def test_load_empty_solid(tmp_path):
    path = tmp_path / "empty.stl"
    path.write_text("solid empty\nendsolid empty\n")
    with pytest.raises(GeometryError, match="no triangles") as err:
        load_stl(path)
    assert "empty.stl" in str(err.value)


def _facet(*verts: tuple[float, float, float]) -> str:
    body = "".join(f"   vertex {x} {y} {z}\n" for x, y, z in verts)
    return f" facet normal 0 0 1\n  outer loop\n{body}  endloop\n endfacet\n"


def test_load_non_finite_and_degenerate(tmp_path):
    nan = tmp_path / "nan.stl"
    nan.write_text("solid a\n" + _facet((0, 0, 0), (1, 0, 0), ("nan", 1, 0)) + "endsolid a\n")
    with pytest.raises(GeometryError, match="non-finite"):
        load_stl(nan)
    flat = tmp_path / "flat.stl"
    flat.write_text("solid a\n" + _facet((0, 0, 0), (1, 0, 0), (2, 0, 0)) + "endsolid a\n")
    with pytest.raises(GeometryError, match="zero area"):
        load_stl(flat)
    some = tmp_path / "some.stl"
    facets = _facet((0, 0, 0), (1, 0, 0), (0, 1, 0)) + _facet((0, 0, 0), (1, 0, 0), (2, 0, 0))
    some.write_text("solid a\n" + facets + "endsolid a\n")
    with pytest.warns(UserWarning, match="dropped 1"):
        assert len(load_stl(some).triangles) == 1


def test_mm_file_message_and_scale(tmp_path):
    m = tine(0)
    path = write_stl(m.scaled(1000.0), tmp_path / "tine_mm.stl")  # 300 "m" tall
    with pytest.raises(GeometryError, match=re.escape("scale: 0.001")):
        load_stl(path)
    back = load_stl(path, scale=0.001)
    assert np.allclose(back.bounds()[1], m.bounds()[1], atol=1e-9)
    assert len(back.triangles) == len(m.triangles)
    half = load_stl(write_stl(m, tmp_path / "t.stl"), scale=0.5)
    assert np.allclose(extent(half), 0.5 * extent(m))
    with pytest.raises(GeometryError, match="scale"):
        load_stl(path, scale=0.0)


def test_check_fits():
    m = box((0, 0, 0), (1, 1, 1))
    check_fits(m, (0, 0, 0), (1, 1, 1), "sandbin")  # touching the walls is inside
    with pytest.raises(GeometryError, match=r"tool pass.*xmax"):
        check_fits(m.translated(0.5, 0, 0), (0, 0, 0), (1, 1, 1), "tool pass")
    with pytest.raises(GeometryError, match="zmin"):
        check_fits(m.translated(0, 0, -0.1), [-1, -1, 0], [2, 2, 2], "bin")


# ----------------------------------------------------------------------------- tools


def test_lifting_cylinder():
    c = lifting_cylinder(inner_diameter_m=0.1, height_m=0.12, bottom_gap_m=0.0005, segments=64)
    r = np.hypot(c.points[:, 0], c.points[:, 1])
    assert np.allclose(r, 0.05, atol=1e-12)
    lo, hi = c.bounds()
    assert lo[2] == pytest.approx(0.0005) and hi[2] == pytest.approx(0.1205)
    assert len(c.triangles) == 128 and not c.is_closed()  # open side surface
    assert c.area() == pytest.approx(2 * math.pi * 0.05 * 0.12, rel=0.01)
    radial = np.einsum("ij,ij->i", c.area_vectors()[:, :2], c.points[c.triangles].mean(1)[:, :2])
    assert np.all(radial > 0)  # consistently outward


@pytest.mark.parametrize("wing", [0, 1, 2, 3])
def test_tine_placement_and_closed(wing):
    m = tine(wing)
    lo, hi = m.bounds()
    assert lo[2] == pytest.approx(0.0, abs=1e-12) and hi[0] == pytest.approx(0.0, abs=1e-12)
    assert lo[1] == pytest.approx(-hi[1]) and hi[2] == pytest.approx(0.30)
    front = m.points[np.argmax(m.points[:, 0])]
    assert front[2] == pytest.approx(0.0, abs=1e-9)  # leading edge at the bottom front
    assert m.is_closed() and m.volume() > 0
    assert edge_stats(m)[0] <= 2


def test_tine_wings_same_width_and_frontal_area():
    meshes = [tine(w) for w in range(4)]
    widths = [extent(m)[1] for m in meshes]
    assert np.allclose(widths, 0.10, rtol=1e-9)
    areas = np.array([m.projected_area(0) for m in meshes])
    assert areas.max() / areas.min() - 1 < 0.02
    # expected: wing 0.10 x 59.4 mm plus the shank above it
    rise = 0.080 * math.sin(math.pi / 4) + 0.004 * math.cos(math.pi / 4)
    assert areas[0] == pytest.approx(0.10 * rise + 0.02 * (0.30 - rise), rel=0.01)
    lengths = [extent(m)[0] for m in meshes]  # different wing angles, different reach
    assert lengths[1] < lengths[0] < lengths[2]


def test_tine_custom_area_and_bad_wing():
    a = [tine(w, wing_projected_area_m2=0.004).projected_area(0) for w in (0, 3)]
    assert a[0] == pytest.approx(a[1], rel=0.02)
    assert a[0] == pytest.approx(0.004 + 0.02 * (0.30 - 0.04), rel=0.01)
    with pytest.raises(GeometryError, match="wing"):
        tine(4)


def test_katinas_table_complete():
    names = ["Org"] + [f"D{i}" for i in (1, 2, 3)] + [f"O{i}" for i in range(1, 5)]
    names += [f"N{i}" for i in range(1, 7)]
    assert sorted(katinas_elements()) == sorted(names)
    assert katinas_elements()["O3"] == ("oval", 0.026, 0.046, 0.013)
    assert katinas_projected_area_m2()["N5"] == pytest.approx(1402e-6)


@pytest.mark.parametrize("name", sorted(katinas_elements()))
def test_ripper_element_bounds_and_area(name):
    family, w, h, d = katinas_elements()[name]
    e = ripper_element(name, holder=False)
    assert np.allclose(extent(e), [d, w, h], rtol=0.03)
    lo, hi = e.bounds()
    assert lo[2] == pytest.approx(0.0, abs=1e-12) and hi[0] == pytest.approx(0.0, abs=1e-12)
    assert e.is_closed() and e.volume() > 0
    assert e.projected_area(0) == pytest.approx(katinas_projected_area_m2()[name], rel=0.03)
    full = ripper_element(name)
    assert extent(full)[1] == pytest.approx(w) and full.bounds()[1][2] == pytest.approx(0.30)
    assert full.bounds()[0][2] == pytest.approx(0.0, abs=1e-12)
    assert full.bounds()[1][0] == pytest.approx(0.0, abs=1e-12)
    assert edge_stats(full)[0] <= 2


def test_ripper_families_shape():
    def widest_height(family: str) -> float:
        e = ripper(0.03, 0.056, 0.015, family, holder=False)
        p = e.points
        return p[np.argmax(np.abs(p[:, 1])), 2] / 0.056

    assert widest_height("delta") < 0.45 < widest_height("oval") < 0.55 < widest_height("nabla")
    areas = {f: ripper(0.03, 0.056, 0.015, f, holder=False).projected_area(0) for f in ("original", "oval")}
    assert areas["original"] > areas["oval"]  # box-like fills more of its bounding box


def test_ripper_unknown_names():
    with pytest.raises(GeometryError) as err:
        ripper_element("D9")
    assert "D9" in str(err.value) and all(n in str(err.value) for n in katinas_elements())
    with pytest.raises(GeometryError, match="family"):
        ripper(0.03, 0.05, 0.01, "trapezoid")


@pytest.mark.parametrize("width", [0.355, 0.508])
def test_mouldboard(width):
    m = mouldboard(width_m=width)
    assert len(m.triangles) < 3000
    lo, hi = m.bounds()
    assert lo[2] == pytest.approx(0.0, abs=1e-12) and hi[0] == pytest.approx(0.0, abs=1e-12)
    share = m.points[np.abs(m.points[:, 2]) < 1e-9]  # cutting edge and share underside
    cut = share[:, 1].max() - share[:, 1].min()
    assert cut == pytest.approx(width, rel=0.05)
    assert share[:, 1].min() == pytest.approx(-share[:, 1].max())  # furrow slice centred
    assert hi[1] > width / 2  # the wing overhangs to +y to turn the slice
    assert hi[2] == pytest.approx(1.3 * 0.30)
    most, oriented = edge_stats(m)
    assert most <= 2 and oriented
    n = m.area_vectors()
    centre = m.points[m.triangles].mean(1)
    upper = (centre[:, 2] > 0.05) & (centre[:, 1] > -width / 2 + 1e-6)  # not the landside
    assert np.all(n[upper, 0] > 0) and np.all(n[upper, 1] > 0)  # faces the soil, pushes to +y


def min_angle_deg(mesh: Mesh) -> float:
    c = mesh.points[mesh.triangles]
    worst = 180.0
    for i in range(3):
        a, b = c[:, (i + 1) % 3] - c[:, i], c[:, (i + 2) % 3] - c[:, i]
        cos = np.einsum("ij,ij->i", a, b) / np.linalg.norm(a, axis=1) / np.linalg.norm(b, axis=1)
        worst = min(worst, float(np.degrees(np.arccos(np.clip(cos, -1, 1))).min()))
    return worst


def test_generated_meshes_write_read_and_triangle_quality(tmp_path):
    meshes = [tine(w) for w in range(4)] + [ripper_element("N6"), ripper_element("Org")]
    meshes += [mouldboard(), mouldboard(0.355), lifting_cylinder()]
    for i, m in enumerate(meshes):
        back = load_stl(write_stl(m, tmp_path / f"m{i}.stl"))
        assert len(back.triangles) == len(m.triangles)
        assert np.allclose(back.bounds()[0], m.bounds()[0], atol=1e-12)
        assert min_angle_deg(m) > 1.0  # LIGGGHTS flags triangles with angles < 0.5 deg


def test_rotation_turns_y_up_into_z_up():
    from calib.geometry import box

    m = box([0, 0, 0], [0.1, 0.3, 0.02]).rotated(90, 0, 0)  # tall in y -> tall in z
    lo, hi = m.bounds()
    assert np.allclose(hi - lo, [0.1, 0.02, 0.3], atol=1e-12)
    assert m.volume() == pytest.approx(0.1 * 0.3 * 0.02)  # orientation (outward normals) kept


def test_mouldboard_shape_from_the_case(tmp_path):
    """tool.mouldboard's angles reach the mesh: a smaller top edge angle lays the top of
    the body back along the travel (a longer body); an impossible shape names its key."""
    import yaml

    from calib.config import load_case
    from calib.decks.bin import tool_mesh
    from calib.errors import ConfigError
    from calib.resources import cases_dir

    def case(**shape):
        data = yaml.safe_load((cases_dir() / "ucgul2020" / "case.yaml").read_text())
        data["tool"]["mouldboard"] = shape
        path = tmp_path / "case.yaml"
        path.write_text(yaml.safe_dump(data))
        return load_case(path)

    x_min = {a: tool_mesh(case(top_edge_angle_deg=a)).bounds()[0][0] for a in (35.0, 50.0, 65.0)}
    assert x_min[35.0] < x_min[50.0] < x_min[65.0]
    assert np.allclose(tool_mesh(case()).points, mouldboard(width_m=0.508).points)  # defaults as before
    with pytest.raises(ConfigError, match="top_lift_deg .* steeper than share_angle_deg") as e:
        tool_mesh(case(share_angle_deg=40.0, top_lift_deg=42.0))
    assert "tool.mouldboard" in str(e.value)
    with pytest.raises(ConfigError, match="width_m .* within 0.1-2 m") as e:  # the tool's own key
        data = yaml.safe_load((cases_dir() / "ucgul2020" / "case.yaml").read_text())
        data["tool"]["width_m"] = 0.05
        (tmp_path / "narrow.yaml").write_text(yaml.safe_dump(data))
        tool_mesh(load_case(tmp_path / "narrow.yaml"))
    assert e.value.key == "tool.width_m"


# Every shipped condition's decks and meshes, digested in a fresh interpreter: run once as
# numpy would on this CPU and once with its AVX-512 paths turned off (the paths an older
# machine takes; glibc's own libm is taken to be the same on both). A store taken to a new machine must find its finished runs under the
# same keys (seen: numpy's vector tan and power on AVX-512 changed the last bits of the
# ripper and mouldboard meshes, so a resumed campaign ran its finished passes again).
_DIGEST_ALL = """
import sys
from calib.doe.load import load_doe
from calib.resources import cases_dir
from calib.simulation import input_digest
for path in sorted(cases_dir().glob('*/doe*.yaml')):
    doe = load_doe(path)  # every shipped doe loads without --params-from
    point = {p.name: p.start if p.start is not None else (p.levels or p.bounds)[0] for p in doe.parameters}
    for c in doe.all_conditions():
        print(path.parent.name, path.name, c, input_digest(doe.case_for(c, point, 1)))
"""


def _avx512_features() -> list[str]:
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as found
    except ImportError:  # numpy 1.x
        from numpy.core._multiarray_umath import __cpu_features__ as found
    return [f for f, on in found.items() if on and (f.startswith("AVX512") or f == "X86_V4")]


def test_meshes_and_decks_render_the_same_bytes_whichever_vector_path_numpy_takes():
    import os
    import subprocess
    import sys

    features = _avx512_features()
    if not features:
        pytest.skip("this CPU has no AVX-512: numpy takes one path only")
    runs = []
    for env in ({}, {"NPY_DISABLE_CPU_FEATURES": " ".join(features)}):
        out = subprocess.run(
            [sys.executable, "-c", _DIGEST_ALL],
            capture_output=True,
            text=True,
            env={**os.environ, **env},
            check=True,
        ).stdout
        runs.append(out.splitlines())
    digested = {" ".join(line.split()[:2]) for line in runs[0]}
    # the generated tools among them: ripper elements, mouldboards, tines, the cylinder
    assert {"katinas2025 doe_sandbin.yaml", "ucgul2020 doe.yaml", "kure2021 doe.yaml"} <= digested
    assert len(runs[0]) > 20
    differ = [a for a, b in zip(*runs, strict=True) if a != b]
    assert not differ, differ


def test_an_stl_path_that_is_a_device_is_named_as_one():
    with pytest.raises(GeometryError, match="is not a regular file"):
        load_stl("/dev/null")


def test_an_stl_whose_edge_joins_many_faces_is_refused_before_liggghts(tmp_path):
    """LIGGGHTS's TriMesh stops at an element of more than 5 neighbours, and a pass reads
    the tool only after its bed is poured: the mesh is refused when it is loaded."""
    import math as _m

    facets = []
    for k in range(8):  # eight fins on one edge, the z axis
        a = 2 * _m.pi * k / 8
        x, y = 0.05 * _m.cos(a), 0.05 * _m.sin(a)
        facets.append(
            f"facet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 0.1\nvertex {x:.6f} {y:.6f} 0.05\n"
            "endloop\nendfacet\n"
        )
    path = tmp_path / "fan.stl"
    path.write_text("solid fan\n" + "".join(facets) + "endsolid fan\n")
    with pytest.raises(GeometryError, match=r"8 triangle\(s\) share edges with more than 5 others \(up to 7"):
        load_stl(path)
    # a closed box is three neighbours a triangle
    write_stl(box((0, 0, 0), (0.1, 0.1, 0.1)), tmp_path / "box.stl")
    assert load_stl(tmp_path / "box.stl").edge_neighbours().max() == 3


def test_a_far_zero_area_sliver_is_dropped_before_the_size_check_and_a_duplicate_facet_named(tmp_path):
    def stl(facets):
        body = "".join(
            "facet normal 0 0 0\nouter loop\n"
            + "".join(f"vertex {x} {y} {z}\n" for x, y, z in f)
            + "endloop\nendfacet\n"
            for f in facets
        )
        return f"solid t\n{body}endsolid t\n"

    tet = [
        [(0, 0, 0), (0, 0.1, 0), (0.1, 0, 0)],
        [(0, 0, 0), (0.1, 0, 0), (0, 0, 0.1)],
        [(0, 0, 0), (0, 0, 0.1), (0, 0.1, 0)],
        [(0.1, 0, 0), (0, 0.1, 0), (0, 0, 0.1)],
    ]
    path = tmp_path / "sliver.stl"
    path.write_text(stl(tet + [[(30, 0, 0), (60, 0, 0), (90, 0, 0)]]))  # collinear: no area
    with pytest.warns(UserWarning, match="dropped 1 zero-area"):
        assert len(load_stl(path).triangles) == 4
    path.write_text(stl(tet + [tet[0]]))
    with pytest.raises(GeometryError, match=r"1 triangle\(s\) repeat another's three corners"):
        load_stl(path)
