from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

pytest.importorskip("dask_jobqueue")


def normalise(script: str) -> str:
    script = script.replace(sys.executable, "PYTHON")
    return re.sub(r"tcp://\S+", "tcp://SCHEDULER", script).strip()


def test_slurm_job_script_matches_reference():
    from calib.executors import slurm_cluster

    cluster = slurm_cluster(mpi_ranks=4, memory="16GB", walltime="08:00:00", queue="compute", account="soil")
    try:
        got = normalise(cluster.job_script())
    finally:
        cluster.close()
    want = (Path(__file__).parent / "data" / "slurm_job.sh").read_text().strip()
    assert got == want


def test_pbs_job_script_reserves_the_mpi_cores():
    from calib.executors import pbs_cluster

    cluster = pbs_cluster(mpi_ranks=8, memory="16GB", queue="workq")
    try:
        script = cluster.job_script()
    finally:
        cluster.close()
    assert "#PBS -l select=1:ncpus=8:mem=16GB" in script and "--nthreads 1" in script


def test_a_stage_says_its_time_left_only_once_it_has_run_a_share_of_its_steps():
    # a pass's first steps carry the restart's read: 80 min read as 439 min at 0 %
    from calib.executors import TIMED_SHARE, stage_left_s

    p = {"stage_t": 0.0, "stage_step": 0, "t": 60.0, "total": 150000}
    assert stage_left_s({**p, "step": int(TIMED_SHARE * 150000) - 1}) is None
    assert stage_left_s({**p, "step": 15000}) == 60.0 * 135000 / 15000


def test_ctrl_c_stops_the_runs_on_dask_workers_too(tmp_path):
    # an interrupted campaign on Dask: the workers' LIGGGHTS would run on for hours with
    # nobody to store their results
    import stat
    import time

    from distributed import LocalCluster

    from calib.decks import Deck
    from calib.executors import DaskExecutor
    from calib.runner import Status, run_deck

    exe = tmp_path / "fake_liggghts"
    exe.write_text(f"#!{sys.executable}\nimport time\nprint('Step Atom', flush=True)\ntime.sleep(300)\n")
    exe.chmod(exe.stat().st_mode | stat.S_IEXEC)
    d = Deck("test", "# deck\n", expected_atoms=100, meta={"dt_s": 1e-4, "steps": 2000})
    # a worker thread in this process: the task needs no import on a worker process
    with LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cluster:
        ex = DaskExecutor(cluster.scheduler_address)
        try:
            f = ex.submit(run_deck, d, tmp_path / "run", 1, 3600.0, str(exe))
            t0 = time.monotonic()
            while not (tmp_path / "run" / "stdout.txt").exists() and time.monotonic() - t0 < 30:
                time.sleep(0.1)
            time.sleep(1.0)
            assert ex.stop_running() == 1
            assert f.result(timeout=30).status == Status.KILLED and time.monotonic() - t0 < 40
        finally:
            ex.shutdown()
