"""Runner on a fake LIGGGHTS (crash, hang, garbage, kill) and classification of the
real LIGGGHTS texts of the lab notes' bad-input table (docs/architecture.md)."""

from __future__ import annotations

import stat
import sys
import time
from pathlib import Path

import pytest

from calib.decks import Deck
from calib.runner import Status, classify, command, run_deck

GOOD = """\
LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)
Setting up run ...
Step Time Atoms KinEng
       0          0        0            0
INFO: Particle insertion ins: inserted 100 particle templates
    1000        0.1      100          0.5
Loop time of 1.5 on 1 procs for 1000 steps with 100 atoms
CALIB_NATOMS 100
Step Time Atoms KinEng
    1000        0.1      100          0.5
    2000        0.2      {end}          0.1
Loop time of 2.5 on 1 procs for 1000 steps with {end} atoms
CALIB_NATOMS_END {end}
{marker}
"""


def fake(tmp_path: Path, body: str) -> str:
    """A stand-in 'liggghts' executable: a Python script with ``body``."""
    exe = tmp_path / "fake_liggghts"
    exe.write_text(f"#!{sys.executable}\nimport sys, time, os, signal\n{body}\n")
    exe.chmod(exe.stat().st_mode | stat.S_IEXEC)
    return str(exe)


def deck(expected: int | None = 100) -> Deck:
    return Deck("test", "# deck\n", expected_atoms=expected, meta={"dt_s": 1e-4, "steps": 2000})


def test_completed(tmp_path):
    exe = fake(tmp_path, f"print({GOOD.format(end=100, marker='CALIB_END ok')!r})")
    out = run_deck(deck(), tmp_path / "run", executable=exe)
    assert out.status == Status.COMPLETED, out.message
    assert out.loop_s == pytest.approx(4.0)
    assert (tmp_path / "run" / "outcome.json").is_file()
    assert (tmp_path / "run" / "in.test").read_text() == "# deck\n"


def test_crash_keeps_liggghts_message(tmp_path):
    exe = fake(
        tmp_path, "print('ERROR: Invalid fix style: \"nve/spheer\" (./src/modify.cpp:850)'); sys.exit(1)"
    )
    out = run_deck(deck(), tmp_path / "run", executable=exe)
    assert out.status == Status.LIGGGHTS_ERROR
    assert "Invalid fix style" in out.message and out.returncode == 1


def test_garbage_output_is_incomplete(tmp_path):
    exe = fake(tmp_path, "print('\\x00\\x01 garbage ### 1 2 3'); print('Step Time'); print('1 2 3 4 5')")
    out = run_deck(deck(), tmp_path / "run", executable=exe)
    assert out.status == Status.INCOMPLETE


def test_hang_times_out_and_kills_the_group(tmp_path):
    pidfile = tmp_path / "child.pid"
    # the fake starts a grandchild (like mpirun's ranks) and hangs
    body = (
        f"import subprocess\np = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(300)'])\n"
        f"open({str(pidfile)!r}, 'w').write(str(p.pid))\ntime.sleep(300)"
    )
    t0 = time.monotonic()
    out = run_deck(deck(), tmp_path / "run", executable=fake(tmp_path, body), timeout_s=2)
    assert out.status == Status.TIMEOUT
    assert time.monotonic() - t0 < 30
    child = int(pidfile.read_text())
    time.sleep(0.5)
    assert not _alive(child)  # no orphan survives


def test_a_hang_after_the_decks_end_keeps_the_results(tmp_path, monkeypatch):
    # an MPI finalize that never returns: the deck printed CALIB_END, the process sleeps on
    import calib.runner

    monkeypatch.setattr(calib.runner, "END_GRACE_S", 1.0)
    body = f"print({GOOD.format(end=100, marker='CALIB_END ok')!r}, flush=True)\ntime.sleep(300)"
    t0 = time.monotonic()
    out = run_deck(deck(), tmp_path / "run", executable=fake(tmp_path, body), timeout_s=120)
    assert out.status == Status.COMPLETED, out.message
    assert time.monotonic() - t0 < 30
    assert any("did not exit" in w for w in out.warnings)


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except FileNotFoundError:
        return False
    return state not in ("Z", "X")  # a zombie has ended; only its entry waits for a reaper


def test_killed_by_signal(tmp_path):
    exe = fake(tmp_path, "os.kill(os.getpid(), signal.SIGKILL)")
    out = run_deck(deck(), tmp_path / "run", executable=exe)
    assert out.status == Status.KILLED and "signal 9" in out.message


def test_a_sigterm_that_liggghts_traps_is_a_kill_and_its_forced_restart_is_removed(tmp_path):
    # what LIGGGHTS does on SIGTERM: a forced restart in its folder, a warning, exit 0
    body = (
        "open('restart_forced_liggghts_123.data', 'wb').write(b'x' * 100)\n"
        "print('Step Atom\\n100 22700\\nWARNING: Forced restart written (./src/output.cpp:427)')"
    )
    out = run_deck(deck(), tmp_path / "run", executable=fake(tmp_path, body))
    assert out.status == Status.KILLED and "signal" in out.message
    assert not list((tmp_path / "run").glob("restart_forced_liggghts_*"))


def test_lost_particles_exit_zero(tmp_path):
    exe = fake(tmp_path, f"print({GOOD.format(end=10, marker='CALIB_END ok')!r})")
    out = run_deck(deck(), tmp_path / "run", executable=exe)
    assert out.status == Status.PARTICLES_LOST and "90 of 100" in out.message


def test_lost_with_large_timestep_is_timestep(tmp_path):
    d = deck()
    d.meta["dt_fraction_rayleigh"] = 0.9
    out = classify(0, GOOD.format(end=0, marker=""), d)
    assert out.status == Status.TIMESTEP_TOO_LARGE


def test_progress_callback(tmp_path):
    seen = []
    body = (
        "import time\nprint('Step Time Atoms KinEng', flush=True)\n"
        "for s in range(0, 3000, 1000):\n    print(f'{s} 0.1 100 0.5', flush=True); time.sleep(1.2)\n"
    )
    run_deck(
        deck(), tmp_path / "run", executable=fake(tmp_path, body), progress=lambda s, n: seen.append((s, n))
    )
    assert seen and all(n == 2000 for _, n in seen)


def test_command_serial_and_mpi():
    assert command("in.x", 1, executable="liggghts")[-4:] == ["-in", "in.x", "-log", "log.liggghts"]
    argv = command("in.x", 2, executable="liggghts")
    assert argv[0] == "mpirun" and "-np" in argv and "--allow-run-as-root" in argv


# LIGGGHTS's own texts for each row of the lab notes' bad-input table
BAD_TABLE = [
    (
        "unknown fix style",
        1,
        'ERROR: Invalid fix style: "nve/spheer" (./src/modify.cpp:850)',
        Status.LIGGGHTS_ERROR,
        "Invalid fix style",
    ),
    (
        "unknown model",
        1,
        "ERROR: Invalid model specified (check for typos and enable at least one model)",
        Status.LIGGGHTS_ERROR,
        "Invalid model",
    ),
    (
        "unknown command",
        1,
        "ERROR: Unknown command: neigh_modifyy    delay 0",
        Status.LIGGGHTS_ERROR,
        "Unknown command",
    ),
    (
        "missing property",
        1,
        "ERROR: Could not locate a fix/property storing value(s) for "
        "coefficientRollingFriction as requested by rolling_model epsd2.",
        Status.LIGGGHTS_ERROR,
        "coefficientRolling",
    ),
    (
        "missing STL",
        1,
        "ERROR on proc 0: Cannot open mesh file ../meshes/nosuch.stl",
        Status.LIGGGHTS_ERROR,
        "Cannot open mesh file",
    ),
    (
        "missing restart",
        1,
        "ERROR on proc 0: Cannot open restart file nosuch.restart",
        Status.LIGGGHTS_ERROR,
        "Cannot open restart",
    ),
    ("soft particles", 1, "ERROR: youngsModulus >= 5e6 required for SI units", Status.LIGGGHTS_ERROR, "5e6"),
    (
        "dt error yes",
        1,
        "ERROR: Fix check/timestep/gran (id ts): time-step is 37.020771 % of rayleigh time",
        Status.TIMESTEP_TOO_LARGE,
        "rayleigh",
    ),
    ("lost error", 1, "ERROR: Lost atoms: original 296 current 296", Status.PARTICLES_LOST, "Lost atoms"),
    (
        "MPI_ABORT without line",
        1,
        "MPI_ABORT was invoked on rank 0 in communicator MPI_COMM_WORLD",
        Status.LIGGGHTS_ERROR,
        "MPI_ABORT",
    ),
    ("SIGFPE", 136, "Signal: Floating point exception (8)", Status.LIGGGHTS_ERROR, "floating point"),
    ("empty deck", 0, "LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)", Status.INCOMPLETE, "CALIB_END"),
    (
        # LIGGGHTS traps SIGTERM: it writes a forced restart and exits 0 (seen on a kill)
        "SIGTERM caught",
        0,
        "Step Atom\n100 22700\nWARNING: Forced restart written (./src/output.cpp:427)",
        Status.KILLED,
        "signal",
    ),
    (
        # stopped while particles were still being inserted: no count to hold against the deck's
        "SIGTERM during the insertion",
        0,
        "WARNING: Forced restart written (./src/output.cpp:427)",
        Status.KILLED,
        "signal",
    ),
]


@pytest.mark.parametrize("name, rc, text, status, words", BAD_TABLE, ids=[r[0] for r in BAD_TABLE])
def test_bad_input_table_is_classified(name, rc, text, status, words):
    out = classify(rc, text + "\n", deck())
    assert out.status == status
    assert words.lower() in out.message.lower()


def test_a_liggghts_that_does_not_tell_its_version_is_an_error_not_a_new_key(tmp_path, monkeypatch):
    # a stand-in banner would change every run key: a whole store would run again
    import calib.runner as runner
    from calib.errors import LiggghtsError

    monkeypatch.setattr(runner, "VERSION_PROBE_S", 1)
    exe = fake(tmp_path, "import time; time.sleep(30)")
    runner.liggghts_version.cache_clear()
    with pytest.raises(LiggghtsError, match="did not tell its version within 1 s"):
        runner.liggghts_version(exe)
    mute = fake(
        tmp_path,
        "print('error while loading shared libraries: libmpi.so.40', file=sys.stderr); sys.exit(127)",
    )
    with pytest.raises(LiggghtsError, match="printed no LIGGGHTS banner .*exit code 127.*libmpi"):
        runner.liggghts_version(mute)
    monkeypatch.setenv("CALIB_LIGGGHTS", str(tmp_path / "nowhere"))  # no LIGGGHTS: nothing runs
    runner.liggghts_version.cache_clear()
    assert runner.liggghts_version() == "unavailable (LiggghtsNotFound)"
    runner.liggghts_version.cache_clear()


def test_the_main_thread_can_stop_the_runs_of_its_worker_threads(tmp_path):
    # Ctrl-C on a campaign: its LIGGGHTS runs sit in their own sessions, out of the
    # terminal's reach, and would hold the exit for as long as they take
    import threading

    from calib.runner import stop_running_simulations

    exe = fake(tmp_path, "print('Step Atom', flush=True); time.sleep(300)")
    outs = []
    worker = threading.Thread(target=lambda: outs.append(run_deck(deck(), tmp_path / "run", executable=exe)))
    t0 = time.monotonic()
    worker.start()
    while not (tmp_path / "run" / "stdout.txt").exists() and time.monotonic() - t0 < 20:
        time.sleep(0.1)
    time.sleep(1.0)
    assert stop_running_simulations() == 1
    worker.join(timeout=30)
    assert outs and outs[0].status == Status.KILLED and time.monotonic() - t0 < 30
    assert stop_running_simulations() == 0


def test_a_run_that_starts_just_after_the_stop_is_stopped_too(tmp_path):
    # a task past its cancel whose LIGGGHTS registers after the stop: the pool's shutdown
    # would wait for it, hours of a pass (seen once in calib stop --now's test)
    from calib.executors import LocalExecutor

    exe = fake(tmp_path, "print('Step Atom', flush=True); time.sleep(300)")
    ex = LocalExecutor(1)
    late = ex.submit(lambda: time.sleep(1.0) or run_deck(deck(), tmp_path / "run", executable=exe))
    t0 = time.monotonic()
    assert ex.stop_running() == 0  # nothing is running yet
    ex.shutdown()
    assert late.result().status == Status.KILLED and time.monotonic() - t0 < 30


@pytest.mark.parametrize(
    "error, stands",
    [
        (ValueError("no pile formed"), True),
        (FileNotFoundError("final.dump"), True),
        (OSError(28, "No space left on device"), False),
    ],
)
def test_a_full_disk_while_measuring_is_no_result(tmp_path, monkeypatch, error, stands):
    """A run whose measure fails for the run's own reason (no pile, no dump) stands as a
    failed measure; a full disk is the machine's: the run errors and runs again."""
    import calib.simulation.aor as aor_mod
    from calib.config import load_case
    from calib.resources import cases_dir
    from calib.runner import Outcome, Status

    monkeypatch.setattr(
        aor_mod, "run_deck", lambda *a, **k: Outcome(Status.COMPLETED, "", run_dir=str(tmp_path))
    )
    monkeypatch.setattr(aor_mod, "write_paraview", lambda *a: {})

    def broken(*a, **k):
        raise error

    monkeypatch.setattr(aor_mod, "read_dump", broken)
    case = load_case(cases_dir() / "smoke" / "aor.yaml")
    if stands:
        assert "error" in aor_mod.simulate_aor(case, tmp_path, 1, None).measures
    else:
        with pytest.raises(OSError):
            aor_mod.simulate_aor(case, tmp_path, 1, None)
