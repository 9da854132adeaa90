"""The diagnose command."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import typer

from calib.cli.app import (
    INTERRUPTED_EXIT,
    _check_mirror,
    _comma_list,
    _fail,
    _overrides,
    _params_from,
    _say_handed_on,
    app,
    folder_arg,
    sigterm_as_interrupt,
)
from calib.errors import CalibError

if TYPE_CHECKING:  # the CLI imports the library lazily, so that --help stays fast
    from calib.doe import Doe


@app.command()
def diagnose(
    doe_file: Path = typer.Argument(..., help="the model: doe.yaml (its case, conditions, parameters)"),
    measured: Path = typer.Option(
        ...,
        "--measured",
        help="recordings CSV: force traces (condition, x_m or t_s, Fx_N[, Fz_N, bed]), a scalar table "
        "(condition, observable, mean, sd, n) or a per-run table (run, seed, angle_deg, ...)",
    ),
    out: Path = typer.Option(
        ..., "--out", parser=folder_arg, help="diagnosis folder (diagnosis.json, diagnosis.html)"
    ),
    params_from: Path = typer.Option(
        None, "--params-from", help="calibrated best.yaml (or its campaign folder) to start from"
    ),
    set_: list[str] = typer.Option([], "--set", help="fixed NAME=VALUE of the model, repeatable"),
    case: Path = typer.Option(None, "--case", help="use this case file instead of the doe's (scale)"),
    calibrate: bool = typer.Option(False, "--calibrate", help="run the doe's calibration first"),
    replicates: int = typer.Option(2, "--replicates", help="seeds per simulated condition (>= 2)"),
    held_out: str = typer.Option(
        None,
        "--held-out",
        help="conditions only scored, never fitted, comma separated (default: the last of 3+)",
    ),
    candidates: str = typer.Option(None, "--candidates", help="catalogue subset, comma separated"),
    cache: Path = typer.Option(
        None,
        "--cache",
        parser=folder_arg,
        help="where the model's simulations are kept and shared (default: $CALIB_CACHE, else $XDG_CACHE_HOME/calib/diagnosis, else ~/.cache/calib/diagnosis)",
    ),
    jobs: int = typer.Option(1, "--jobs", help="simulations at once"),
    mirror: Path = typer.Option(
        None,
        "--mirror",
        parser=folder_arg,
        help="keep a copy of the model's cached runs (cache/<model hash>), of the re-calibration and "
        "calibration stores and of the diagnosis here, after every finished run; a new machine "
        "resumes from it (e.g. a folder under results/ that is committed)",
    ),
    mirror_beds: bool = typer.Option(
        False, "--mirror-beds", help="with --mirror: also each bed that two finished runs share, xz-packed"
    ),
    dry_run: bool = typer.Option(
        False,
        "--dry-run",
        help="check the inputs and print what the diagnosis would run and cost; run nothing",
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="print only the verdict"),
    verbose: bool = typer.Option(False, "--verbose", "-v", help="also print every candidate's fit"),
):
    """Name the physics the model misses, add it, re-calibrate, compare before and after.

    It locates where the model misses the recordings and writes diagnosis.json and
    diagnosis.html.

    Example: calib diagnose kure2021/doe_diagnose --measured cases/kure2021/recordings_table4.csv
    --out diag --held-out wing3
    """
    from calib.campaign import run_campaign
    from calib.diagnosis import DiagnosisMirror, calibration_doe, check_inputs
    from calib.diagnosis import diagnose as run_diag
    from calib.diagnosis.sims import default_cache
    from calib.doe import load_doe

    with sigterm_as_interrupt():  # SIGTERM stops the running passes as Ctrl-C does
        try:
            handed = _params_from(params_from)
            fixed = {**handed, **_overrides(set_)}
            if jobs < 1:
                raise CalibError(f"--jobs {jobs}: give a number of simulations at once >= 1")
            names = _comma_list(candidates, "--candidates")
            held = _comma_list(held_out, "--held-out")
            _check_mirror(mirror, mirror_beds)
            keep = DiagnosisMirror(mirror, mirror_beds) if mirror is not None else None
            if keep is not None:
                keep.check(out, cache or default_cache())

            def model(point: dict) -> Doe:
                """The doe with ``point`` (a calibration's) fixed on top of the given values."""
                # the calibrated point is where the model stands, searched parameters included;
                # under --calibrate the search would override a value fixed for them: refused
                return load_doe(
                    doe_file,
                    case=case,
                    fixed={**fixed, **point},
                    fixed_may_be_searched=not calibrate or bool(point),
                )

            doe = model({})
            _say_handed_on(params_from, handed, doe)
            from calib.runner import local_concurrency

            at_once, crowded = local_concurrency(jobs, doe.np)  # as calib run: priced at what fits
            if crowded and not quiet:
                typer.echo(f"note: {crowded}")
            if dry_run:
                _print_plan(
                    doe, model, measured, out, replicates, held, names, cache, calibrate, at_once, keep
                )
                return
            if calibrate and doe.parameters:
                # the recordings and options are read first: hours of calibration must not
                # end in a CSV's typo
                _, rec = check_inputs(doe, measured, replicates=replicates, held_out=held, candidates=names)
                # the held-out conditions are scored, never fitted: not in the calibration either
                folder = out / "calibration"
                res = run_campaign(
                    calibration_doe(doe, rec, held),
                    folder,
                    jobs=jobs,
                    quiet=quiet,
                    mirror=keep.campaign_for(folder) if keep else None,
                    mirror_beds=mirror_beds,
                )
                doe = model(res.best_point or {})
            result = run_diag(
                doe,
                measured,
                out,
                replicates=replicates,
                held_out=held,
                candidates=names,
                jobs=jobs,
                cache=cache,
                quiet=quiet,
                mirror=keep,
            )
        except CalibError as exc:
            _fail(exc)
        except KeyboardInterrupt:
            typer.echo(
                "diagnosis interrupted: its running simulations were stopped; the same command "
                "reuses the simulations it finished (kept in its cache, --cache)",
                err=True,
            )
            raise typer.Exit(INTERRUPTED_EXIT) from None
    _print_diagnosis(result, out, verbose, quiet)


def _print_plan(
    doe,
    model,
    measured: Path,
    out: Path,
    replicates: int,
    held,
    names,
    cache,
    calibrate: bool,
    jobs: int,
    mirror,
) -> None:
    """``--dry-run``: the inputs checked as a diagnosis checks them, then its steps priced
    (and, under --calibrate, the calibration's plan first). ``model(point)``: ``doe`` with
    ``point`` fixed."""
    import tempfile

    from calib.best import calibrated_parameters
    from calib.diagnosis import calibration_doe, check_inputs, split_conditions
    from calib.diagnosis.plan import diagnosis_plan, format_diagnosis_plan
    from calib.plan import campaign_plan, format_plan, planned_folder

    settings, rec = check_inputs(doe, measured, replicates=replicates, held_out=held, candidates=names)
    with tempfile.TemporaryDirectory(prefix="calib-plan-") as empty:
        if calibrate and doe.parameters:
            folder = out / "calibration"
            kept = mirror.campaign_for(folder) if mirror else None
            planned = planned_folder(folder, kept)
            typer.echo(
                format_plan(campaign_plan(calibration_doe(doe, rec, held), planned, mirror=kept), jobs)
            )
            try:  # where the calibration stands so far decides the diagnosis's model and cache
                doe = model(calibrated_parameters(planned))
                typer.echo("then the diagnosis, priced at the calibration's best point so far:")
            except CalibError:  # no point yet: the model (and so its cache) is not known
                cache, mirror = Path(empty), None
                typer.echo(
                    "then the diagnosis, priced at the case's own values of the searched parameters, "
                    "none of its runs counted as cached (the calibrated model decides its cache):"
                )
        plan = diagnosis_plan(
            doe,
            split_conditions(doe, rec, held),
            out,
            replicates=replicates,
            candidates=names,
            cache=cache,
            settings=settings,
            mirror=mirror,
        )
    typer.echo(format_diagnosis_plan(plan, jobs))


def _print_diagnosis(result: dict, out: Path, verbose: bool, quiet: bool = False) -> None:
    """The verdict; unless ``quiet``, the fit before and after against its floor, the
    cost, the files."""
    top = result["missing_physics"][0]
    typer.echo(f"mismatch detected: {result['mismatch']['detected']}; missing physics: {top['effect']}")
    if quiet:
        return
    said = [top["evidence"] if top["effect"] == "unexplained" else "", result["note"]]
    if any(said):
        typer.echo(" ".join(x for x in said if x))
    if verbose:
        for r in result["missing_physics"]:
            params = ", ".join(f"{k} = {v:.4g}" for k, v in r.get("parameters", {}).items())
            typer.echo(f"  {r['effect']:28} {r.get('evidence', '')} {params}")
    f = result["fit"]
    u, uh = f["before"]["units"], f["before"].get("held_out_units", f["before"]["units"])
    typer.echo(
        f"fit rmse: before {f['before']['rmse']:.3g} {u} (held out {f['before']['held_out_rmse']:.3g} {uh}), "
        f"after {f['after']['rmse']:.3g} {u} (held out {f['after']['held_out_rmse']:.3g} {uh}; "
        f"floor {f['before']['held_out_rmse_floor']:.3g} {uh})"
    )
    if f["held_out_conditions"]:
        # an RMSE weighs a noisy level like a sharp one; chi^2 weighs each by its scatter
        b, a = f["before"]["held_out_chi2_per_feature"], f["after"]["held_out_chi2_per_feature"]
        typer.echo(
            f"held out, each feature in units of its scatter: chi2 per feature before {b:.3g}, "
            f"after {a:.3g} (about 1 where nothing is missing)"
        )
    typer.echo(
        f"simulations started: {result['cost']['simulations_started']} (cache {result['cost']['cache']})"
    )
    typer.echo(f"written {out / 'diagnosis.json'}")
    typer.echo(f"report: {out / 'diagnosis.html'}")
