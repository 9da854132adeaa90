"""Tests of calib.parsers on small inline LIGGGHTS outputs."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from calib.errors import ParseError
from calib.parsers import (
    read_ave_time,
    read_dump,
    read_dumps,
    read_fix_print,
    read_log,
)

LOG = """\
LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, compiled 2023-01-01)
units           si
thermo_style    custom step time atoms ke f_cyl[1] cpu
print "CALIB_BED_ZMAX ${zmax}"
Setting up run at Fri Dec 12 16:03:00 2025

Memory usage per processor = 5.12 Mbytes
    Step           Time          Atoms         KinEng         cyl[1]            CPU
       0              0              0              0              0              0
INFO: Particle insertion ins: 1234.5 particle templates/sec
insertion: proc 0 at step 1, 350 particles inserted (total 350)
     100         0.0025            350     0.00123456          -0.25     0.12345
WARNING: time-step is 37.02 % of rayleigh time
     200          0.005            350   0.000987654      1.5e-3           0.24
     300         0.0075            350
Loop time of 1.25 on 2 procs for 300 steps with 350 atoms

Pair  time (%) = 0.5 (40.0)
Nlocal:    175 ave 180 max 170 min
Histogram: 1 0 0 0 0 0 0 0 0 1
CALIB_BED_ZMAX 0.158
Setting up run at Fri Dec 12 16:03:02 2025

Memory usage per processor = 5.12 Mbytes
Step Atoms cyl[1]
     300  350 0.1
     400  349 0.2
Loop time of 0.75 on 2 procs for 100 steps with 349 atoms

CALIB_END done
"""


def test_log_two_runs_and_interleaved_lines() -> None:
    log = read_log(text=LOG)
    assert len(log.runs) == 2
    r0, r1 = log.runs
    assert r0.columns == ["Step", "Time", "Atoms", "KinEng", "cyl[1]", "CPU"]
    # The 4-field row at step 300 has the wrong field count and is dropped.
    assert r0.data["Step"].tolist() == [0, 100, 200]
    assert r0.data["Step"].dtype == np.int64
    assert r0.data["cyl[1]"].tolist() == pytest.approx([0.0, -0.25, 1.5e-3])
    assert (r0.loop_time_s, r0.nprocs, r0.nsteps, r0.natoms) == (1.25, 2, 300, 350)
    assert r1.columns == ["Step", "Atoms", "cyl[1]"]
    assert r1.data["Atoms"].tolist() == [350, 349]
    assert r1.natoms == 349 and r1.finished
    assert log.total_loop_time_s == pytest.approx(2.0)
    assert log.warnings == ["WARNING: time-step is 37.02 % of rayleigh time"]
    assert log.errors == []
    # The echoed print command is not a marker; the printed line is.
    assert log.markers == {"BED_ZMAX": "0.158", "END": "done"}


def test_log_error_lines() -> None:
    text = (
        "LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)\n"
        'ERROR: Invalid fix style: "nve/spheer" (../modify.cpp:123)\n'
        "ERROR on proc 0: Cannot open mesh file meshes/cyl.stl (../input_mesh_tri.cpp:80)\n"
        "MPI_ABORT was invoked on rank 0 in communicator MPI_COMM_WORLD\n"
    )
    log = read_log(text=text)
    assert log.runs == []
    assert len(log.errors) == 2
    assert log.errors[1].startswith("ERROR on proc 0: Cannot open mesh file")
    assert log.total_loop_time_s == 0.0


def test_log_truncated_mid_run() -> None:
    cut = LOG[: LOG.index("     200")] + "     200          0.005    3"
    log = read_log(text=cut)
    assert len(log.runs) == 1
    run = log.runs[0]
    assert not run.finished and run.loop_time_s is None and run.natoms is None
    assert run.data["Step"].tolist() == [0, 100]


def test_log_header_without_step_column() -> None:
    text = (
        "Memory usage per processor = 1 Mbytes\n"
        "Time Atoms\n"
        "0.0 10\n"
        "0.1 10\n"
        "Loop time of 0.1 on 1 procs for 10 steps with 10 atoms\n"
    )
    run = read_log(text=text).runs[0]
    assert run.columns == ["Time", "Atoms"]
    assert run.data["Time"].tolist() == [0.0, 0.1]


def test_log_file_and_missing_file(tmp_path: Path) -> None:
    p = tmp_path / "log.liggghts"
    p.write_text(LOG)
    assert len(read_log(p).runs) == 2
    assert read_log(str(p)).file == str(p)
    with pytest.raises(ParseError, match="nolog"):
        read_log(tmp_path / "nolog")


def test_log_large_is_fast() -> None:
    rows = "\n".join(f"{i} {i * 1e-4:.6g} 4000 {i * 0.5:.6g}" for i in range(100_000))
    text = (
        "Step Time Atoms KinEng\n"
        + rows
        + "\nINFO: x\n1 2\n"
        + "Loop time of 3 on 1 procs for 100000 steps with 4000 atoms\n"
    )
    t0 = time.perf_counter()
    run = read_log(text=text).runs[0]
    assert time.perf_counter() - t0 < 5.0
    assert len(run.data) == 100_000
    assert run.data["KinEng"].iloc[-1] == pytest.approx(99_999 * 0.5)


FIX_PRINT = """\
# t_s x_m Fx_N Fy_N Fz_N
0.01 0.001 10.5 0.1 -2
0.02 0.002 11.5 -0.1 -3
0.03 0.003 12"""


def test_fix_print_truncated_last_row() -> None:
    df = read_fix_print(text=FIX_PRINT)
    assert list(df.columns) == ["t_s", "x_m", "Fx_N", "Fy_N", "Fz_N"]
    assert df.shape == (2, 5)
    assert df["Fx_N"].tolist() == [10.5, 11.5]


def test_fix_print_title_only_and_missing(tmp_path: Path) -> None:
    p = tmp_path / "force.txt"
    p.write_text("# t_s x_m Fx_N Fy_N Fz_N\n")
    df = read_fix_print(p)
    assert df.empty and list(df.columns) == ["t_s", "x_m", "Fx_N", "Fy_N", "Fz_N"]
    with pytest.raises(ParseError, match="absent.txt"):
        read_fix_print(tmp_path / "absent.txt")


def test_fix_print_bad_middle_row_and_default_title() -> None:
    bad = "# a b\n1 2\n3\n4 5\n"
    with pytest.raises(ParseError, match="line 3"):
        read_fix_print(text=bad)
    # The default title of fix print does not name the columns.
    with pytest.raises(ParseError, match="expected 6"):
        read_fix_print(text="# Fix print output for fix pr\n1 2 3 4 5\n2 3 4 5 6\n")
    with pytest.raises(ParseError, match="title"):
        read_fix_print(text="1 2 3\n")


def test_ave_time() -> None:
    text = (
        "# Time-averaged data for fix av\n"
        "# TimeStep f_tine[1] f_tine[2] f_tine[3]\n"
        "100 -40.5 0.25 7.5\n"
        "200 -41.5 0.5 8.5\n"
    )
    df = read_ave_time(text=text)
    assert list(df.columns) == ["TimeStep", "f_tine[1]", "f_tine[2]", "f_tine[3]"]
    assert df["TimeStep"].tolist() == [100, 200]
    assert df["f_tine[1]"].mean() == pytest.approx(-41.0)


def _snapshot(step: int, rows: list[str], natoms: int | None = None) -> str:
    n = len(rows) if natoms is None else natoms
    head = (
        f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\n"
        "ITEM: BOX BOUNDS ff ff ff\n-0.1 0.1\n-0.2 0.2\n0 0.3\n"
        "ITEM: ATOMS id type x y z radius vx vy vz\n"
    )
    return head + "".join(r + "\n" for r in rows)


ROWS = [
    "3 1 0.03 0.0 0.01 0.0025 0 0 -0.1",
    "1 1 0.01 0.0 0.01 0.0025 0 0 0",
    "2 2 0.02 0.0 0.01 0.0030 0 0 0",
]


def test_dump_single_sorted_by_id(tmp_path: Path) -> None:
    p = tmp_path / "final.dump"
    p.write_text(_snapshot(5000, ROWS))
    snap = read_dump(p)
    assert snap.timestep == 5000 and snap.natoms == 3
    assert snap.box.shape == (3, 2)
    assert snap.box[1].tolist() == [-0.2, 0.2]
    assert snap.atoms["id"].tolist() == [1, 2, 3]
    assert snap.atoms["x"].tolist() == [0.01, 0.02, 0.03]
    assert snap.atoms["type"].dtype == np.int64
    assert list(snap.atoms.columns) == [
        "id",
        "type",
        "x",
        "y",
        "z",
        "radius",
        "vx",
        "vy",
        "vz",
    ]


def test_dumps_several_snapshots_and_zero_atoms() -> None:
    text = _snapshot(0, []) + _snapshot(100, ROWS) + _snapshot(200, ROWS[:2])
    snaps = read_dumps(text=text)
    assert [s.timestep for s in snaps] == [0, 100, 200]
    assert snaps[0].natoms == 0 and snaps[0].atoms.empty
    assert "radius" in snaps[0].atoms.columns
    assert len(snaps[2].atoms) == 2
    assert read_dump(text=text).timestep == 200


def test_dump_truncated() -> None:
    with pytest.raises(ParseError, match="truncated: 2 of 3 atoms"):
        read_dump(text=_snapshot(1, ROWS[:2], natoms=3))
    # A partial last row does not count as an atom.
    cut = _snapshot(1, ROWS)[:-15]
    with pytest.raises(ParseError, match="truncated: 2 of 3 atoms"):
        read_dump(text=cut)
    with pytest.raises(ParseError, match="bad dump header"):
        read_dump(text="ITEM: TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n")
    with pytest.raises(ParseError, match="not a dump"):
        read_dump(text="hello\n")


def test_log_drops_garbled_row_with_right_field_count() -> None:
    text = "Step Atoms KinEng\n0 10 0.5\n100 10 0.4x\n200 10 0.3\n"
    run = read_log(text=text).runs[0]
    assert run.data["Step"].tolist() == [0, 200]
    assert run.data["KinEng"].tolist() == [0.5, 0.3]


def test_ave_time_vector_mode_is_rejected() -> None:
    text = "# Time-averaged data for fix av\n# TimeStep Number-of-rows\n# Row c_1\n100 2\n1 0.5\n2 0.7\n"
    with pytest.raises(ParseError, match="vector mode"):
        read_ave_time(text=text)
