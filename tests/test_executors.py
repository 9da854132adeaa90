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
