"""Commands on campaigns: run, report, stop, status, paper."""

from __future__ import annotations

from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from calib.cli.app import (
    EXECUTORS,
    INTERRUPTED_EXIT,
    _check_mirror,
    _comma_list,
    _fail,
    _overrides,
    _params_from,
    _say_handed_on,
    _until,
    _walltime_s,
    app,
    folder_arg,
    sigterm_as_interrupt,
)
from calib.errors import CalibError, CampaignStopped

if TYPE_CHECKING:  # the CLI imports the library lazily, so that --help stays fast
    from calib.campaign import CampaignResult


WALLTIME_EXIT = 3  # `calib run --walltime` stopped before the campaign's end: run it again


@app.command()
def run(
    doe_file: Path = typer.Argument(
        ..., help="campaign description (doe.yaml), or a shipped one (smoke/doe_aor)"
    ),
    out: Path = typer.Option(
        None,
        "--out",
        parser=folder_arg,
        help="campaign folder (default: ./<doe file name>.campaign in the current folder, e.g. ./doe_aor.campaign)",
    ),
    jobs: int = typer.Option(
        0, "--jobs", help="simulations at once (0, the default: the doe's jobs)", show_default=False
    ),
    case: Path = typer.Option(None, "--case", help="use this case file instead of the doe's (scale)"),
    budget: int = typer.Option(
        None,
        "--budget",
        help="replace the doe's budget (simulations, replicates and verification seeds included)",
    ),
    set_: list[str] = typer.Option([], "--set", help="fixed NAME=VALUE for every run, repeatable"),
    params_from: Path = typer.Option(
        None, "--params-from", help="fix the parameters of an earlier campaign (its best.yaml, or its folder)"
    ),
    conditions: str = typer.Option(
        None, "--conditions", help="only these fitting conditions, comma separated"
    ),
    validate: str = typer.Option(
        None, "--validate", help="only these validation conditions, comma separated (a first look)"
    ),
    validation_replicates: int = typer.Option(
        None, "--validation-replicates", help="replace the doe's seeds per validation condition"
    ),
    executor: str = typer.Option("local", "--executor", help="local (thread pool) or dask"),
    scheduler: str = typer.Option(
        None, "--scheduler", help="Dask scheduler address (default: a LocalCluster)"
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress display"),
    verbose: bool = typer.Option(False, "--verbose", "-v", help="also list every run that did not complete"),
    retry_timeouts: bool = typer.Option(
        False, "--retry-timeouts", help="run again the stored runs that failed on their timeout"
    ),
    dry_run: bool = typer.Option(
        False,
        "--dry-run",
        help="check the doe and say what it would run and cost; run no simulation (liggghts is asked only for its version, part of every run key)",
    ),
    mirror: Path = typer.Option(
        None,
        "--mirror",
        parser=folder_arg,
        help="after every finished run, copy the store and beds' records here (off the run folders' disk)",
    ),
    mirror_beds: bool = typer.Option(
        False,
        "--mirror-beds",
        help="with --mirror: also each bed that two finished runs share, xz-packed (10 MB for 43.5k "
        "spheres), so that a new machine resuming from the mirror does not pour it again",
    ),
    walltime: str = typer.Option(
        None,
        "--walltime",
        help="start no simulation whose estimate ends after this (2h45m, 165m, 02:45:00), then stop (exit code 3)",
    ),
    until: str = typer.Option(
        None,
        "--until",
        help="as --walltime, to a clock time (14:55, the one nearest to now, so past midnight too; or 2026-12-22T14:55): one deadline for a chain of runs",
    ),
):
    """Run a calibration campaign; resumes from its store, then writes the report.

    Example: calib run smoke/doe_aor --out out/aor --jobs 2 (add --dry-run to see its cost first)
    """

    import sys
    import time

    from calib.campaign import run_campaign
    from calib.doe import load_doe
    from calib.executors import make_executor
    from calib.report import write_report

    t0 = time.time()  # a walltime counts from here: loading the doe and starting Dask take time too
    try:
        if executor not in EXECUTORS:
            raise CalibError(f"--executor {executor!r}: choose one of {', '.join(EXECUTORS)}")
        if jobs < 0:
            raise CalibError(f"--jobs {jobs}: give a number of simulations at once >= 1 (0: the doe's jobs)")
        if walltime is not None and until is not None:
            raise CalibError("--walltime and --until both given: give one (how long, or until when)")
        if scheduler and executor != "dask":
            raise CalibError(f"--scheduler {scheduler} is a Dask scheduler: give --executor dask too")
        walltime_s, deadline = _walltime_s(walltime), _until(until, t0)
        if deadline is not None and deadline <= t0:
            typer.echo(
                f"--until {until}: that is {(t0 - deadline) / 60:.0f} min ago; no simulation starts", err=True
            )
        elif deadline is not None:  # said in full: a clock time past midnight is tomorrow's
            when = datetime.fromtimestamp(deadline).strftime("%Y-%m-%d %H:%M")
            typer.echo(
                f"--until {until}: {when} local time, {(deadline - t0) / 60:.0f} min from now", err=True
            )
        handed = _params_from(params_from)
        fixed = {**handed, **_overrides(set_)}
        only = _comma_list(conditions, "--conditions")
        vonly = _comma_list(validate, "--validate")
        doe = load_doe(
            doe_file,
            case=case,
            fixed=fixed,
            budget=budget,
            only=only,
            validate_only=vonly,
            validation_replicates=validation_replicates,
        )
        _say_handed_on(params_from, handed, doe)
        if doe.diagnosis:  # a typo there is found now, not when a diagnosis starts from this campaign
            from calib.diagnosis.inputs import diagnosis_settings

            diagnosis_settings(doe)
        folder = out or Path.cwd() / f"{doe_file.stem}.campaign"
        from calib.store import STORE_FILE

        _check_mirror(mirror, mirror_beds, folder)
        at_once = jobs or doe.jobs
        if executor == "local":
            from calib.runner import check_ranks, local_concurrency

            check_ranks(doe.np, f"{doe.source}: np")
            at_once, crowded = local_concurrency(at_once, doe.np)
            if crowded and not quiet:
                typer.echo(f"note: {crowded}")

        if dry_run:
            from calib.plan import campaign_plan, format_plan, planned_folder

            planned = planned_folder(folder, mirror)
            plan = campaign_plan(doe, planned, retry_timeouts, jobs or None, mirror=mirror)
            # a job's whole length (--walltime), or what is left until the deadline (--until)
            minutes, by_deadline = None, False
            if walltime_s is not None:
                minutes = walltime_s / 60
            elif deadline is not None:
                minutes, by_deadline = max(0.0, deadline - t0) / 60, True
            typer.echo(format_plan(plan, at_once, minutes, deadline=by_deadline))
            return
        ex = make_executor(executor, jobs or doe.jobs, scheduler) if executor != "local" else None
        with sigterm_as_interrupt():  # calib stop --now: the running passes stop, checkpoints kept
            try:
                res = run_campaign(
                    doe,
                    folder,
                    jobs=jobs or None,
                    quiet=quiet,
                    executor=ex,
                    walltime_s=walltime_s,
                    walltime_from=t0,
                    walltime_until=deadline,
                    mirror=mirror,
                    mirror_beds=mirror_beds,
                    retry_timeouts=retry_timeouts,
                    command=_resume_command(sys.argv[1:]),
                )
            except CampaignStopped as exc:  # asked for: the report shows what is done
                typer.echo(str(exc), err=True)
                typer.echo(f"report: {write_report(doe, folder)}")
                if exc.never_fits or exc.failing or exc.unrun:  # not finished, and not by the clock
                    raise typer.Exit(1) from None
                if exc.by_walltime:  # not finished: a batch script resubmits on this code
                    raise typer.Exit(WALLTIME_EXIT) from None
                return
            except KeyboardInterrupt:
                typer.echo(
                    f"campaign {doe.name} interrupted: its running simulations were stopped; the same "
                    f"command resumes it (calib status {folder} says what is left)",
                    err=True,
                )
                raise typer.Exit(INTERRUPTED_EXIT) from None
            finally:
                if ex is not None:
                    ex.shutdown()
        page = write_report(doe, folder)
    except CalibError as exc:
        _fail(exc)
    _say_campaign(res, folder, page, verbose)
    if res.total and not res.completed:
        typer.echo(
            f"error: none of the {res.total} simulations completed; their messages are in the report "
            f"and in {folder / STORE_FILE}",
            err=True,
        )
        raise typer.Exit(1)


def _resume_command(argv: list[str]) -> str:
    """The command that goes on with this campaign, for ``calib status``: run from this
    folder (its paths may be relative), without this session's --walltime or --until (a
    clock time of today would start nothing tomorrow)."""
    import shlex

    kept, skip = [], False
    for a in argv:
        if skip:
            skip = False
            continue
        if a in ("--walltime", "--until"):
            skip = True
            continue
        if a.startswith(("--walltime=", "--until=")):
            continue
        kept.append(a)
    return f"cd {shlex.quote(str(Path.cwd()))} && " + shlex.join(["calib", *kept])


def _say_campaign(res: CampaignResult, folder: Path, page: Path, verbose: bool) -> None:
    """What a finished ``calib run`` prints: counts, the verdict, where everything went."""
    from calib.best import verification_text
    from calib.optimisers import declaration_state, out_of_reach_text
    from calib.store import STORE_FILE, Store

    typer.echo(f"{res.started} simulations started, {res.total} in the store ({folder / STORE_FILE})")
    if res.declared and not res.declared.verified:
        typer.echo(
            f"{declaration_state(False)} after {res.declared.runs_used} simulations "
            f"({res.declared.note}): {res.declared.point}"
        )
    elif res.declared:
        typer.echo(f"calibrated after {res.declared.runs_used} simulations: {res.declared.point}")
    else:
        if res.out_of_reach:
            typer.echo("search stopped early: " + out_of_reach_text(res.out_of_reach))
        typer.echo(f"not declared within the budget; best estimate so far: {res.best_point}")
    last = (Store(folder / STORE_FILE).get_meta("verifications") or [None])[-1]
    if last:
        typer.echo(f"verification: {verification_text(last)}")
    typer.echo(f"best parameters: {folder / 'best.yaml'}")
    typer.echo(f"report: {page}")
    for name in ("best_case.yaml", "runs.csv"):
        if (folder / name).is_file():
            typer.echo(f"{'calibrated case' if name.endswith('yaml') else 'every run'}: {folder / name}")
    if verbose:
        for r in res.records:
            if not r.ok:
                typer.echo(f"  {r.status} {r.condition} seed {r.replicate} {r.params}: {r.message[:200]}")


@app.command()
def report(
    campaign: Path = typer.Argument(..., help="campaign folder (holds campaign.sqlite)"),
    doe_file: Path = typer.Option(None, "--doe", help="doe.yaml (default: the one the campaign ran)"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="print nothing but errors"),
    verbose: bool = typer.Option(False, "--verbose", "-v", help="also say how many runs the store holds"),
):
    """Write report.html for a campaign folder from its store.

    Example: calib report out/aor
    """
    from calib.campaign.checks import changed_targets, check_same_campaign
    from calib.doe import load_doe
    from calib.report import write_report
    from calib.resources import find_stored_doe
    from calib.store import Store, store_in

    try:
        db = store_in(campaign)
        st = Store(db, readonly=True)
        stored_doe = st.get_meta("doe")
        if doe_file is None:
            stored = (stored_doe or {}).get("source", "")
            doe_file = find_stored_doe(stored)
            if doe_file is None:
                raise CalibError(
                    f"{db}: the doe.yaml its campaign ran ({stored or 'not recorded'}) is not here; "
                    "give it with --doe cases/.../doe.yaml"
                )
        doe = load_doe(doe_file)
        # a report of one doe over another's runs would judge them against the wrong targets
        ran = (st.get_meta("case") or {}).get("test")
        check_same_campaign(stored_doe, doe, campaign, "give --doe the doe.yaml that ran it", ran)
        if changed := changed_targets(st.get_meta("targets"), doe):
            typer.echo(
                f"warning: {doe.source} states other targets than the campaign ran "
                f"({'; '.join(changed)}): the report judges its runs by the doe's; give --doe the "
                "doe.yaml that ran it to see them as they were judged",
                err=True,
            )
    except CalibError as exc:
        _fail(exc)
    page = write_report(doe, campaign)
    if verbose:
        typer.echo(f"{st.count()} runs in {db} ({st.finished_count()} finished); doe {doe.source}")
    if not quiet:
        typer.echo(str(page))


@app.command()
def stop(
    campaign: Path = typer.Argument(..., help="campaign folder (holds campaign.sqlite)"),
    now: bool = typer.Option(
        False,
        "--now",
        help="stop the running simulations too: each pass keeps its checkpoints and, on this "
        "machine, goes on from the newest when the campaign resumes",
    ),
):
    """Stop a running campaign once its running simulations end (--now: at once).

    They finish and are stored, none starts after them, and `calib run` with the same
    doe resumes it. With --now the campaign stops them (as Ctrl-C would) and exits: a
    pass longer than 10 minutes goes on from its newest checkpoint, a shorter one
    starts again.

    Example: calib stop out/reduced/kure2021
    """
    from calib.campaign.lock import HolderElsewhere, interrupt_holder, lock_holder
    from calib.executors import request_stop
    from calib.store import CampaignState, Store, store_in

    try:
        state = Store(store_in(campaign, "give the folder that calib run --out wrote"), readonly=True).state()
        if state is CampaignState.FINISHED:  # a STOP there would only puzzle its next resume
            typer.echo(
                f"campaign {campaign} finished already: nothing runs there, so there is nothing to stop"
            )
            return
        # a STOP left behind is cleared by the next calib run anyway: where no calib run holds
        # the folder, and (for a plain stop) no run of the store may still be going on another
        # host sharing it, there is nothing to stop
        if lock_holder(campaign) is None and (now or not _may_run_elsewhere(campaign)):
            typer.echo(f"no calib run is working on {campaign} now: there is nothing to stop")
            return
        path = request_stop(campaign)
        pid, elsewhere = 0, ""
        if now:  # the STOP first: no simulation starts while the holder is found and signalled
            try:
                pid = interrupt_holder(campaign)
            except HolderElsewhere as exc:  # the STOP written still stops it, once its runs end
                elsewhere = exc.host
    except CalibError as exc:
        _fail(exc)
    if pid:
        typer.echo(
            f"stopping now ({path}): the calib run working there (pid {pid}) stops its running "
            f"simulations, keeps their checkpoints and exits; calib status {campaign} shows it"
        )
        return
    if elsewhere:
        typer.echo(f"the calib run working on {campaign} runs on {elsewhere}, not here: ", nl=False)
    typer.echo(
        f"stop requested ({path}): the campaign starts no more simulations and exits once the "
        f"running ones end; calib status {campaign} shows them"
    )


def _may_run_elsewhere(campaign: Path) -> bool:
    """Whether a run of the campaign's store is running, or may be, on another host (its
    worker there cannot be asked): a STOP file is how such a run learns to stop."""
    from calib.status import worker_alive
    from calib.store import RunState, Store, store_in

    recs = Store(store_in(campaign), readonly=True).records(finished_only=False)
    return any(r.status == RunState.RUNNING and worker_alive(r.worker) is not False for r in recs)


@app.command()
def status(
    campaigns: list[Path] = typer.Argument(..., help="campaign folders (each holds campaign.sqlite)"),
):
    """Say where campaigns stand, from their stores alone. Safe while they run.

    Runs done, failed, running and left, their cost, and whether the search has declared.

    Example: calib status out/reduced/kure2021_table3 out/reduced/ucgul2020
    """
    from calib.status import campaign_status, format_status

    bad = []
    for c in campaigns:  # one folder without a store does not hide the others
        try:
            typer.echo(format_status(campaign_status(c)))
        except CalibError as exc:
            typer.echo(f"error: {exc}", err=True)
            bad.append(c)
    if bad:
        raise typer.Exit(2)


@app.command()
def paper(
    name: str = typer.Argument(..., help="kure2021, katinas2025 or ucgul2020"),
    campaigns: list[Path] = typer.Argument(
        ..., help="campaign folders, in the order the paper's flow runs them"
    ),
    out: Path = typer.Option(
        None, "--out", dir_okay=False, help="Markdown file (default: ./<name>_comparison.md)"
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="print only where the comparison went"),
    verbose: bool = typer.Option(False, "--verbose", "-v", help="also list the files written beside it"),
):
    """Set a paper's tables beside this project's campaign results (Markdown, JSON and PNGs).

    Example: calib paper kure2021 out/reduced/kure2021 out/reduced/kure2021_table3 --out cmp.md
    """
    from calib.papers import write

    target = out or Path.cwd() / f"{name}_comparison.md"
    try:
        path = write(name, campaigns, target)
    except (CalibError, FileNotFoundError, ValueError) as exc:
        _fail(exc)
    if not quiet:
        typer.echo(path.read_text())
    typer.echo(f"written to {path}")
    if verbose:
        for f in sorted(path.parent.glob(f"{path.stem}*")):
            if f != path:
                typer.echo(f"  {f}")
