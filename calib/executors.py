"""Where a campaign's simulations run: a local thread pool (the default) or Dask.

Both take the same job, :func:`execute_run`: one simulation from plain data (the case
as a dict, paths as strings), returning plain data. The campaign claims each run in its
store *before* submitting it (so a parameter set is never submitted twice at once) and
writes each result as its future completes (so a lost worker or a killed client loses
no finished run). LIGGGHTS's timeout is enforced by the runner inside the task, around
the LIGGGHTS process itself, and a killed worker's LIGGGHTS gets SIGTERM from the
kernel (PR_SET_PDEATHSIG), so no rank outlives its worker.

Dask: ``DaskExecutor(address)`` connects to a running scheduler (e.g. one started by
dask-jobqueue on SLURM or PBS, see ``docs/cluster.md``); without an address it starts a
LocalCluster with ``jobs`` single-threaded worker processes. MPI ranks per run are
started inside the task (``mpirun -np N``), since dask-jobqueue does not manage MPI.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from calib.jsonable import write_json_whole
from calib.runner import stop_running_simulations

STOP_FILE = "STOP"  # in a campaign folder: start no more simulations (``calib stop``)
PROGRESS_FILE = "progress.json"  # in a run folder: its last progress (ProgressFile)
NOT_STARTED = "not_started"  # a job's answer when it found a stop request before its start
WALLTIME = "walltime"  # why a job did not start: it would have ended after the campaign's walltime


@dataclass(frozen=True)
class StartWindow:
    """Whether a queued run may still start under a campaign's walltime
    (``calib run --walltime``): only if its estimated wall time ends before the walltime
    does. Plain data, checked on the worker as the run reaches a slot."""

    ends_at: float  # epoch s: when the campaign's walltime ends
    run_s: float  # deck estimate of the run (s), its bed left out
    bed_s: float = 0.0  # deck estimate of its bed (s), paid if the bed is not made by then
    bed_dir: str = ""  # the bed's folder ("" : no bed); its bed is paid until it is made
    ratio: float = 1.0  # wall time / deck estimate when the run was queued
    ratio_file: str = ""  # where the campaign keeps the ratio as its runs end ("": none)

    def allows(self, now: float) -> bool:
        from calib.beds import bed_made  # beds pulls the decks and pandas: not for calib stop

        bed = self.bed_s if self.bed_dir and not bed_made(Path(self.bed_dir)) else 0.0
        return now + (self.run_s + bed) * self.current_ratio() <= self.ends_at

    def current_ratio(self) -> float:
        """The ratio as the campaign last wrote it (runs of its batch that ended since
        this one was queued refine it), else the one at queueing."""
        try:
            return float(json.loads(Path(self.ratio_file).read_text())["ratio"])
        except (OSError, ValueError, KeyError, TypeError):
            return self.ratio


def request_stop(folder: Path) -> Path:
    """Ask the campaign in ``folder`` to start no more simulations: those running finish
    and are stored, the queued ones stay claimable, and the campaign exits."""
    path = Path(folder) / STOP_FILE
    path.write_text(f"stop requested at {time.strftime('%Y-%m-%d %H:%M:%S')} (calib stop)\n")
    return path


def stop_requested(folder: Path) -> bool:
    return (Path(folder) / STOP_FILE).is_file()


def clear_stop(folder: Path) -> None:
    (Path(folder) / STOP_FILE).unlink(missing_ok=True)


def execute_run(
    case_data: dict,
    source: str | None,
    run_dir: str,
    beds_dir: str,
    bed_case_data: dict,
    np_ranks: int,
    overrides: dict | None = None,
) -> dict[str, Any]:
    """One simulation, from plain data to plain data (safe to ship to a Dask worker).

    ``status`` is a :class:`calib.store.RunState` value: completed, failed (with
    LIGGGHTS's class in ``failure``) or errored (a Python or system error, or LIGGGHTS
    killed by a signal from outside: run again on resume)."""
    from calib.config import Case
    from calib.runner import Status
    from calib.simulation import simulate

    src = Path(source) if source else None
    t0 = time.time()
    try:
        res = simulate(
            Case(data=case_data, source=src, overrides=dict(overrides or {})),  # errors name the run's values
            Path(run_dir),
            np_ranks=np_ranks,
            beds_dir=Path(beds_dir),
            bed_case=Case(data=bed_case_data, source=src),
            progress=ProgressFile(Path(run_dir)),
            warn=False,  # said once by the campaign's preflight_doe
        )
        measures = dict(res.measures)
        message = res.outcome.message
        status, failure = "completed", ""
        if res.outcome.status == Status.KILLED:
            # a signal from outside (out of memory, a kill, a job's end) says nothing of the
            # case: not a result; a resumed campaign runs it again, from its checkpoint
            status, failure = "errored", res.outcome.status.value
        elif res.outcome.status != Status.COMPLETED:
            status, failure = "failed", res.outcome.status.value
        elif "error" in measures:
            status, failure, message = "failed", "measure_failed", measures["error"]
        return {
            "status": status,
            "failure": failure,
            "measures": measures,
            "message": message,
            "wall_s": res.outcome.wall_s,
            "loop_s": res.outcome.loop_s,
            "started": t0,
            "ended": time.time(),
        }
    except Exception as exc:  # a crash of one run is data, not the end of the campaign
        return {
            "status": "errored",
            "failure": "",
            "measures": {},
            "message": f"{type(exc).__name__}: {exc}",
            "wall_s": time.time() - t0,
            "loop_s": 0.0,
            "started": t0,
            "ended": time.time(),
        }


class ProgressFile:
    """A run's progress as ``<run_dir>/progress.json`` ({stage, step, total, t, and the
    stage's first sighting stage_t, stage_step}; t in Unix seconds), written at most every
    ``every_s`` seconds: a campaign reads it to show each running job, from a thread or
    from another machine's worker, and it is still there after a crash."""

    every_s = 2.0

    def __init__(self, run_dir: Path):
        self.path = Path(run_dir) / PROGRESS_FILE
        self.last = 0.0
        self.stage: tuple[str, float, int] | None = None  # (name, first t, first step)

    def __call__(self, stage: str, step: int, total: int) -> None:
        now = time.time()
        if self.stage is None or self.stage[0] != stage:
            self.stage = (stage, now, step)
        if now - self.last < self.every_s and step < total:
            return
        self.last = now
        _, t0, s0 = self.stage
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            p = {"stage": stage, "step": step, "total": total, "t": now, "stage_t": t0, "stage_step": s0}
            write_json_whole(self.path, p)
        except OSError:
            pass  # a display, not a result


def stage_text(p: dict[str, Any]) -> str:
    """A running job's stage and share from its progress.json ('starting' before it has one)."""
    total = p.get("total")
    return f"{p['stage']} {100 * p['step'] / total:.0f} %" if total else "starting"


TIMED_SHARE = 0.01  # the share of a stage's steps run before its time left is said


def stage_left_s(p: dict[str, Any], since: tuple[float, int] | None = None) -> float | None:
    """Seconds left in a progress.json's stage at its rate since ``since`` (t, step), or
    else since the stage's first sighting the file records; None until the stage has run
    :data:`TIMED_SHARE` of its steps (its first steps carry the restart's read and the
    first neighbour lists: a pass of 80 min read as 439 min at 0 %)."""
    stage_t, stage_step = since or (p.get("stage_t"), p.get("stage_step"))
    step, total, t = p.get("step"), p.get("total"), p.get("t")
    nums = (stage_t, stage_step, step, total, t)
    if not all(isinstance(x, int | float) for x in nums) or step <= stage_step or t <= stage_t:
        return None
    if step - stage_step < TIMED_SHARE * total:
        return None
    return (total - step) * (t - stage_t) / (step - stage_step)


def read_progress(run_dir: Path) -> dict[str, Any] | None:
    """The last progress a run wrote (None if none yet)."""
    try:
        return json.loads((Path(run_dir) / PROGRESS_FILE).read_text())
    except (OSError, ValueError):
        return None


def clear_progress(run_dir: Path) -> None:
    """Forget the progress an earlier attempt of this run wrote: a run queued again would
    otherwise show as running at that attempt's last step."""
    (Path(run_dir) / PROGRESS_FILE).unlink(missing_ok=True)


@dataclass(frozen=True)
class RunJob:
    """What a worker needs to run one claimed simulation: plain data, shipped as it is
    to a Dask worker (:func:`execute_run`'s arguments, and the walltime's window)."""

    case_data: dict
    source: str | None  # the case file, for paths relative to it
    run_dir: str
    beds_dir: str
    bed_case_data: dict
    np_ranks: int
    window: StartWindow | None = None  # None: no walltime
    # the host whose disk holds the store: only a worker there writes to it (SQLite's WAL
    # is not safe from other hosts over a shared filesystem); "" for any
    store_host: str = ""
    # the case values this run sets over its file's (Case.overrides), for its errors
    overrides: dict = field(default_factory=dict)

    def args(self) -> tuple:
        return (
            self.case_data,
            self.source,
            self.run_dir,
            self.beds_dir,
            self.bed_case_data,
            self.np_ranks,
            self.overrides,
        )


def execute_claimed(store_path: str, key: str, job: RunJob) -> dict[str, Any]:
    """:func:`execute_run` for a claimed run: marked running in the store when its process
    starts (a worker that cannot reach the store still runs it); not started at all
    (``{"status": NOT_STARTED}``, its row left claimable) once a stop is requested, or
    (``"reason": WALLTIME``) when the job's window says it would end too late."""
    import os
    import socket

    # checked as the job reaches a slot, on the worker: the campaign folder holds the run
    # folders, so every worker that can run a job can see the request
    if stop_requested(Path(store_path).parent):
        return {"status": NOT_STARTED}
    if job.window is not None and not job.window.allows(time.time()):
        return {"status": NOT_STARTED, "reason": WALLTIME}
    worker = f"{socket.gethostname()}:{os.getpid()}"
    if job.store_host in ("", socket.gethostname()):
        try:
            from calib.store import Store

            Store(store_path).start(key, worker)
        except Exception:  # noqa: BLE001 - the state is a display; the run matters more
            pass
    # the client stores who ran it (and when: execute_run's "started"), where the worker
    # could not (another host)
    return {**execute_run(*job.args()), "worker": worker}


class LocalExecutor:
    """Simulations in a thread pool: each one is a LIGGGHTS subprocess."""

    name = "local"

    #: how often a stopped pool's shutdown stops again the LIGGGHTS that started late
    STRAGGLER_POLL_S = 0.5

    def __init__(self, jobs: int = 1):
        self.pool = ThreadPoolExecutor(max_workers=max(1, jobs), thread_name_prefix="calib-run")
        self.futures: list[Future] = []
        self.stopped = False

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        f = self.pool.submit(fn, *args)
        self.futures.append(f)
        return f

    def as_completed(self, futures: Iterable[Any]) -> Iterator[Any]:
        pending = set(futures)
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            yield from done

    def stop_running(self) -> int:
        """Stop the LIGGGHTS runs of this process's pool (:func:`stop_running_simulations`)."""
        self.stopped = True
        return stop_running_simulations()

    def shutdown(self) -> None:
        """Wait for the pool's runs. After :meth:`stop_running`, a run whose LIGGGHTS started
        just as the stop came (a task past its cancel, not yet registered) is stopped too:
        else the exit would wait for it, hours of a pass."""
        if self.stopped:
            while not all(f.done() for f in self.futures):
                stop_running_simulations()
                wait(self.futures, timeout=self.STRAGGLER_POLL_S)
        self.pool.shutdown(wait=True)


def _warm_up() -> bool:
    import calib.simulation  # noqa: F401

    return True


class DaskExecutor:
    """Simulations as Dask tasks (``distributed``): a scheduler address, or a LocalCluster."""

    name = "dask"

    def __init__(self, address: str | None = None, jobs: int = 1):
        from distributed import Client, LocalCluster

        self.cluster = None
        if address:
            self.client = Client(address)
        else:
            # one single-threaded worker process per simulation slot
            self.cluster = LocalCluster(
                n_workers=max(1, jobs), threads_per_worker=1, processes=True, dashboard_address=None
            )
            self.client = Client(self.cluster)
        # import calib on every worker now, not inside the first simulation's time
        self.client.run(_warm_up)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:
        # pure=False: the store, not Dask's cache, decides what is already done
        return self.client.submit(fn, *args, pure=False, retries=1)

    def as_completed(self, futures: Iterable[Any]) -> Iterator[Any]:
        from distributed import as_completed

        yield from as_completed(list(futures))

    def stop_running(self) -> int:
        """Stop the LIGGGHTS runs on every worker (:func:`stop_running_simulations` on
        each); a worker that fails to answer keeps its runs."""
        try:
            answers = self.client.run(stop_running_simulations, on_error="return")
        except Exception:  # a lost scheduler: nothing more can be stopped from here
            return 0
        return sum(n for n in answers.values() if isinstance(n, int))

    def shutdown(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def make_executor(kind: str, jobs: int, address: str | None = None) -> LocalExecutor | DaskExecutor:
    if kind == "local":
        return LocalExecutor(jobs)
    if kind == "dask":
        return DaskExecutor(address, jobs)
    raise ValueError(f"unknown executor '{kind}' (local or dask)")


def slurm_cluster(
    mpi_ranks: int = 1,
    memory: str = "8GB",
    walltime: str = "04:00:00",
    queue: str | None = None,
    account: str | None = None,
    **kw: Any,
):
    """A dask-jobqueue SLURMCluster for calib: one worker per SLURM job running one
    simulation at a time (one Dask thread), with ``mpi_ranks`` CPUs reserved for the
    ``mpirun -np N`` that each task starts itself (set the doe's ``np`` to match).
    Scale it with ``cluster.scale(jobs=K)`` and pass ``cluster.scheduler_address`` to
    ``calib run --executor dask --scheduler``; the run folders must be on a shared
    file system."""
    from dask_jobqueue import SLURMCluster

    return SLURMCluster(
        cores=1,
        processes=1,
        job_cpu=mpi_ranks,
        memory=memory,
        walltime=walltime,
        queue=queue,
        account=account,
        **kw,
    )


def pbs_cluster(
    mpi_ranks: int = 1,
    memory: str = "8GB",
    walltime: str = "04:00:00",
    queue: str | None = None,
    account: str | None = None,
    **kw: Any,
):
    """The same for PBS (dask-jobqueue PBSCluster): ``ncpus`` = ``mpi_ranks``."""
    from dask_jobqueue import PBSCluster

    return PBSCluster(
        cores=1,
        processes=1,
        resource_spec=f"select=1:ncpus={mpi_ranks}:mem={memory}",
        memory=memory,
        walltime=walltime,
        queue=queue,
        account=account,
        **kw,
    )
