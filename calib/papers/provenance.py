"""Where a comparison's numbers come from: each store's campaign, runs and seeds, the
command that rebuilds the comparison, and the ranges its parameters were searched in
(a calibrated value at an end of its range may have its best beyond it)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from calib.config.names import value_problem
from calib.papers.common import _number, _with_unit
from calib.store import STORE_FILE, Store


def seed_ranges(seeds: list[int]) -> str:
    """Seeds as compact ranges: [1, 2, 3, 501, 503] -> '1-3, 501, 503'."""
    runs: list[list[int]] = []
    for s in sorted(set(seeds)):
        if runs and s == runs[-1][1] + 1:
            runs[-1][1] = s
        else:
            runs.append([s, s])
    return ", ".join(str(a) if a == b else f"{a}-{b}" for a, b in runs)


def sources(folders: list[Path]) -> list[dict[str, Any]]:
    """What each of a comparison's stores holds: its folder as given, its campaign's name,
    its finished and completed runs, and the seeds of the completed runs by phase (design,
    search, verify, validate). A folder without a store is listed with ``runs`` 0."""
    rows = []
    for folder in folders:
        db = Path(folder) / STORE_FILE
        if not db.is_file():
            rows.append({"folder": str(folder), "campaign": None, "runs": 0, "completed": 0, "seeds": {}})
            continue
        st = Store(db, readonly=True)
        recs = st.records()
        by_phase: dict[str, list[int]] = {}
        for r in recs:
            if r.ok:
                by_phase.setdefault(r.phase, []).append(r.replicate)
        rows.append(
            {
                "folder": str(folder),
                "campaign": (st.get_meta("doe") or {}).get("name"),
                "runs": len(recs),
                "completed": sum(r.ok for r in recs),
                "seeds": {phase: seed_ranges(s) for phase, s in sorted(by_phase.items())},
            }
        )
    return rows


def sources_markdown(name: str, rows: list[dict[str, Any]], out: Path) -> str:
    """The comparison's closing section: the command that rebuilds it and, per store, its
    campaign, runs and seeds, so each number above can be traced to its rows."""
    folders = " ".join(r["folder"] for r in rows)
    lines = [
        "",
        "## Where these numbers come from",
        "",
        f"Rebuilt from the stores alone with `calib paper {name} {folders} --out {out}`. Each store's"
        " rows (`calib status <folder>`, or `calib.read_campaign`) hold every run above: its point,"
        " seed, condition and measures. In a bin test the runs at one seed share its bed; the numbers above say how"
        " many seeds each mean has (n).",
        "",
        "| store | campaign | finished runs (completed) | seeds of the completed runs, by phase |",
        "|---|---|---|---|",
    ]
    for r in rows:
        seeds = "; ".join(f"{p}: {s}" for p, s in r["seeds"].items()) or "none"
        campaign = r["campaign"] or ("unnamed" if r["runs"] else "no store")
        lines.append(f"| `{r['folder']}` | {campaign} | {r['runs']} ({r['completed']}) | {seeds} |")
    return "\n".join(lines) + "\n"


#: how near an end of its searched range (a share of the range, in the search's own scale)
#: a chosen value is said to sit at that end
AT_BOUND_SHARE = 0.01


def searched_ranges(store: Store) -> list[Any]:
    """The searched parameters (:class:`calib.space.Parameter`) of the campaign in
    ``store``: as its store kept them, or, for a store from before that, from a doe file
    of the campaign's name in the folder of the doe it ran (a doe renamed there, such as
    ucgul2020's ``doe_e_Y.yaml``, is found too). [] when none is found."""
    from calib.space import Parameter

    meta = store.get_meta("doe") or {}
    kept = meta.get("parameters")
    if kept is not None:
        return [Parameter.from_range_record(q) for q in kept]
    return _ranges_from_doe_files(meta)


def _ranges_from_doe_files(meta: dict[str, Any]) -> list[Any]:
    from calib.doe import load_doe
    from calib.errors import CalibError
    from calib.resources import find_stored_doe

    path = find_stored_doe(meta.get("source", ""))
    if path is None:
        return []
    for candidate in [path, *sorted(p for p in path.parent.glob("*.yaml") if p != path)]:
        try:
            doe = load_doe(candidate)
        except CalibError:
            continue
        if doe.name == meta.get("name"):
            return list(doe.parameters)
    return []


def at_bounds(point: dict[str, Any] | None, params: list[Any]) -> list[dict[str, Any]]:
    """The continuous parameters of ``point`` that sit at an end of their searched range
    (within ``AT_BOUND_SHARE`` of it): ``{name, end ('lower'/'upper'), value, bounds}``.
    A calibration there may have its best beyond the range."""
    out = []
    for p in params:
        if p.discrete or not point or p.name not in point or not _number(point[p.name]):
            continue
        u = p.to_unit(point[p.name])
        if not -AT_BOUND_SHARE <= u <= 1 + AT_BOUND_SHARE:
            continue  # outside the range: not the range it was searched in (a doe edited since)
        if AT_BOUND_SHARE < u < 1 - AT_BOUND_SHARE:
            continue
        lower = u <= AT_BOUND_SHARE
        end_value = p.bounds[0] if lower else p.bounds[1]
        # a limit of the value itself (friction 0, restitution 1) is no range to widen
        step = 1e-6 * max(abs(end_value), 1e-9)
        if value_problem(p.name, end_value - step if lower else end_value + step):
            continue
        end = "lower" if lower else "upper"
        out.append({"name": p.name, "end": end, "value": point[p.name], "bounds": list(p.bounds)})
    return out


def at_bounds_text(rows: list[dict[str, Any]]) -> str:
    """' E 1.5 MPa sits at the lower end of its searched range (1.5 MPa to 8 MPa): ...',
    or '' for no row."""
    if not rows:
        return ""

    def bare(name: str, v: Any) -> str:  # the value and its unit, without the name
        return _with_unit(name, v)[len(name) + 1 :]

    parts = [
        f"{_with_unit(r['name'], r['value'])} sits at the {r['end']} end of its searched range "
        f"({bare(r['name'], r['bounds'][0])} to {bare(r['name'], r['bounds'][1])})"
        for r in rows
    ]
    return " " + "; ".join(parts) + ": the best point may lie beyond it, so widen the range to tell."
