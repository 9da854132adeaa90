"""Commands on one case: render, simulate, contact."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from calib.cli.app import _fail, _overrides, app, folder_arg
from calib.config import Case, apply_overrides, load_case, resolve_name
from calib.errors import CalibError, ConfigError
from calib.resources import find_case

if TYPE_CHECKING:  # the CLI imports the library lazily, so that --help stays fast
    pass


def _with_set(case: Case, set_: list[str]) -> Case:
    """``case`` with the --set values; a bad one is named as given on the command line,
    not blamed on the case file."""
    values = _overrides(set_)
    try:
        return apply_overrides(case, values)
    except ConfigError as exc:
        bad = next((n for n in values if exc.key and resolve_name(n) == exc.key), None)
        shown = f"{bad}={values[bad]!r}" if bad is not None else " ".join(set_)
        raise CalibError(
            f"--set {shown}, given on the command line for {case.source}: {exc.message}"
        ) from None


@app.command()
def render(
    case: str = typer.Argument(..., help="case YAML, or a shipped case such as smoke/aor"),
    out: Path = typer.Option(..., "--out", parser=folder_arg, help="folder for the decks and meshes"),
    set_: list[str] = typer.Option([], "--set", help="NAME=VALUE override, repeatable"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="print only the written files"),
    verbose: bool = typer.Option(False, "--verbose", "-v", help="also print the resolved case (YAML)"),
):
    """Write the LIGGGHTS decks and STL meshes of a case without running them.

    Example: calib render smoke/plough --out decks/plough
    """
    from calib.simulation import preflight, render_case, render_summary

    try:
        c = load_case(find_case(case))
        if set_:
            c = _with_set(c, set_)
        preflight(c)  # what calib simulate would refuse before LIGGGHTS (a short timeout...)
        paths = render_case(c, out)
        summary = render_summary(c)
    except CalibError as exc:
        _fail(exc)
    for p in paths:
        typer.echo(str(p))
    if not quiet:
        for line in summary:
            typer.echo(line)
    if verbose:
        import yaml

        typer.echo(yaml.safe_dump(json.loads(json.dumps(c.data, default=str)), sort_keys=False).rstrip())


@app.command()
def simulate(
    case: str = typer.Argument(..., help="case YAML, or a shipped case such as smoke/aor"),
    out: Path = typer.Option(..., "--out", parser=folder_arg, help="run folder"),
    set_: list[str] = typer.Option([], "--set", help="NAME=VALUE override, repeatable"),
    np: int = typer.Option(
        0, "--np", help="MPI ranks (0, the default: the case's run.np)", show_default=False
    ),
    vtk: float = typer.Option(
        0.0,
        "--vtk",
        help="ParaView frames every so many simulated seconds (post/particles.pvd, and post/tool.pvd or a pile's post/cylinder.pvd)",
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress display"),
    verbose: bool = typer.Option(False, "--verbose", "-v", help="also print LIGGGHTS's warnings"),
):
    """Run one case through LIGGGHTS; write result.json (and force.csv for a tool).

    Example: calib simulate smoke/sandbin --out runs/tine --set depth=0.1 --vtk 0.05
    """
    from calib.simulation import simulate as run_sim

    try:
        if np < 0:
            raise CalibError(f"--np {np}: give MPI ranks >= 1 (0: the case's run.np)")
        from calib.runner import check_ranks

        check_ranks(np, "--np")
        c = load_case(find_case(case))
        if set_:
            c = _with_set(c, set_)
        if vtk:
            c = apply_overrides(c, {"run.vtk_every_s": vtk})
        from calib.progress import StepProgress

        prog = None if quiet else StepProgress()
        res = run_sim(c, out, np_ranks=np or None, progress=prog)
        if prog is not None:
            prog.done()
    except CalibError as exc:
        _fail(exc)
    o = res.outcome
    typer.echo(f"{o.status.value}: {o.message}" if o.message else o.status.value)
    if verbose:
        for w in o.warnings:
            typer.echo(f"LIGGGHTS: {w}")
    shown = {k: v for k, v in res.measures.items() if not isinstance(v, list)}
    typer.echo(json.dumps(shown, indent=1))
    typer.echo(f"results in {out / 'result.json'}")
    if (out / "force.csv").is_file():
        typer.echo(f"force trace in {out / 'force.csv'}")
    for pvd in sorted((out / "post").glob("*.pvd")):
        typer.echo(f"ParaView: {pvd}")
    if not res.ok:
        raise typer.Exit(1)


@app.command()
def contact(
    case: str = typer.Argument(..., help="case YAML, or a shipped case such as kure2021/case"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object instead of tables"),
    out: Path | None = typer.Option(
        None, "--out", parser=folder_arg, help="keep the probe runs in this folder"
    ),
    load_n: float = typer.Option(
        0.0, "--load-N", help="static load for torque and cohesion (N); 0 = 10 times the particle's weight"
    ),
    set_: list[str] = typer.Option([], "--set", help="NAME=VALUE override, repeatable"),
    quiet: bool = typer.Option(
        False, "--quiet", "-q", help="print nothing but errors; exit 1 if a probe failed"
    ),
    verbose: bool = typer.Option(False, "--verbose", "-v", help="also print the JSON after the tables"),
):
    """Measure the case's contact law with two-body LIGGGHTS runs, beside the target law.

    Example: calib contact kure2021/case --json
    """
    from calib.contact_probe import probe, render_report

    try:
        if not (math.isfinite(load_n) and load_n >= 0):
            raise CalibError(
                f"--load-N {load_n:g}: give a load in newtons > 0 (or 0 for 10 times the particle's weight)"
            )
        c = load_case(find_case(case))
        if set_:
            c = _with_set(c, set_)
        report = probe(c, out, load_N=load_n or None)
    except (CalibError, RuntimeError) as exc:
        _fail(exc, 2 if isinstance(exc, CalibError) else 1)
    if not quiet:
        typer.echo(json.dumps(report, indent=1) if as_json else render_report(report))
        if verbose and not as_json:
            typer.echo(json.dumps(report, indent=1))
