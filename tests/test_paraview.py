"""ParaView output: the .pvd index of LIGGGHTS's particle frames and the moving mesh."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import meshio
import numpy as np

from calib import geometry
from calib.paraview import particle_frames, write_series


def test_frames_are_indexed_in_step_order_with_the_mesh_at_each(tmp_path):
    post = tmp_path / "post"
    post.mkdir()
    for step in (2000, 1000, 3000):  # LIGGGHTS names frames by step; order is not alphabetical
        (post / f"particles_{step}.vtu").write_text("<VTKFile/>")
    (tmp_path / "meshes").mkdir()
    geometry.write_stl(geometry.box([0, 0, 0], [0.1, 0.1, 0.1]), tmp_path / "meshes" / "tool.stl")
    written = write_series(
        tmp_path, 1e-4, 1000, tmp_path / "meshes" / "tool.stl", lambda t: (2.0 * t, 0.0, -0.05)
    )
    assert [p.name for p in written] == ["particles.pvd", "tool.pvd"]
    assert [s for s, _ in particle_frames(post)] == [1000, 2000, 3000]
    sets = ET.parse(post / "particles.pvd").getroot().findall(".//DataSet")
    assert [float(d.get("timestep")) for d in sets] == [0.0, 0.1, 0.2]
    assert sets[1].get("file") == "particles_2000.vtu"
    tool = ET.parse(post / "tool.pvd").getroot().findall(".//DataSet")
    last = meshio.read(post / tool[-1].get("file"))
    assert np.allclose(last.points[:, 0].min(), 0.4) and np.allclose(last.points[:, 2].min(), -0.05)


def test_no_frames_no_index(tmp_path):
    (tmp_path / "post").mkdir()
    assert write_series(tmp_path, 1e-4, 0) == []


def test_pictures_that_fail_leave_the_simulation_a_result(tmp_path):
    # the run ended well: a frame index it cannot write is said, not a run to do again
    from calib.config import load_case
    from calib.decks import aor_deck
    from calib.resources import cases_dir
    from calib.simulation.output import write_paraview

    case = load_case(cases_dir() / "smoke" / "aor.yaml").with_values({"run.vtk_every_s": 0.05})
    out = write_paraview(tmp_path, aor_deck(case), case)  # no stdout.txt to read the steps from
    assert list(out) == ["paraview_error"] and out["paraview_error"]
    off = case.with_values({"run.vtk_every_s": 0.0})
    assert write_paraview(tmp_path, aor_deck(off), off) == {}
