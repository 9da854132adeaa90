"""A doe's measured targets: each one's condition and measure checked, a recorded trace
read into its mean and scatter (``targets:`` and ``validation.targets``)."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from calib.config import MEASURES_BY_TEST, Case, apply_overrides, measure_problem, validate
from calib.config.case_schema import MEASURE_LIMITS
from calib.doe.schema import TARGET_SCHEMA, doe_error
from calib.errors import did_you_mean, with_article
from calib.space import Target

#: the measures a recorded force trace gives, and the trace's column each one is read from
TRACE_COLUMNS = {"draught_N": "Fx_N", "vertical_N": "Fz_N"}


def load_targets(raw: Any, path: Path, key: str, conditions: dict) -> list[Target]:
    out = []
    seen: dict[tuple[str, str, Any], str] = {}
    for i, t in enumerate(raw or []):
        tkey = f"{key}[{i}]"
        v = validate(t, TARGET_SCHEMA, path, tkey + ".")
        if not v["condition"] and len(conditions) > 1:
            raise doe_error(
                f"a target needs its condition where the doe has several ({', '.join(conditions)})",
                t,
                tkey + ".condition",
                path,
            )
        cond = v["condition"] or next(iter(conditions))
        same = (v["measure"], cond, tuple(v["window_m"] or ()))
        if same in seen:  # two means for one quantity: the fit would chase both
            raise doe_error(
                f"{seen[same]} already targets {v['measure']} in condition {cond}"
                + (f" over window_m {list(v['window_m'])}" if v["window_m"] else ""),
                t,
                tkey,
                path,
            )
        seen[same] = tkey
        if cond not in conditions:
            raise doe_error(
                f"unknown condition '{cond}'; defined: {', '.join(conditions)}",
                t,
                tkey + ".condition",
                path,
                "condition",
            )
        trace = None
        win = None
        if v["window_m"] is not None:  # checked by travel_window
            win = (float(v["window_m"][0]), float(v["window_m"][1]))
        if v["trace"]:
            tp = (path.parent / v["trace"]).resolve()
            if not tp.is_file():
                raise doe_error(f"trace file not found: {tp}", t, tkey + ".trace", path, "trace")
            col = TRACE_COLUMNS.get(v["measure"])
            if col is None:
                raise doe_error(
                    f"a recorded trace gives {' or '.join(f'{m} ({c})' for m, c in TRACE_COLUMNS.items())}; "
                    f"{v['measure']} needs its mean and sd instead",
                    t,
                    tkey + ".trace",
                    path,
                    "trace",
                )
            trace = _read_trace(
                tp, col, lambda msg, t=t, tkey=tkey: doe_error(msg, t, tkey + ".trace", path, "trace")
            )
            sel = trace if win is None else trace[(trace.x_m >= win[0]) & (trace.x_m <= win[1])]
            if len(sel) < 2:
                lo, hi = float(trace.x_m.min()), float(trace.x_m.max())
                raise doe_error(
                    f"trace {tp} has {len(sel)} sample(s) in window_m [{win[0]:g}, {win[1]:g}]; it "
                    f"covers x_m {lo:g}-{hi:g}: move the window inside it",
                    t,
                    tkey + ".window_m",
                    path,
                    "window_m",
                )
            if v["mean"] is None:
                v["mean"] = float(sel[col].mean())
            if v["sd"] is None:
                v["sd"] = float(sel[col].std(ddof=1))
                if v["tolerance"] is None and v["sd"] > 0:
                    # the force's wobble along one pass, not the spread of the mean between
                    # repeated tests: a margin of k x it may be far wider than the lab's
                    warnings.warn(
                        f"{path}: target {v['name'] or v['measure'] + '@' + cond}: its sd "
                        f"{v['sd']:.4g} is the recorded trace's fluctuation in the window, not the "
                        "spread between repeated tests, and its margin is the doe's tolerance k x that; give "
                        "sd (the repeats' spread) or tolerance to say how close it must come",
                        stacklevel=2,
                    )
                if not v["sd"] > 0:  # a flat trace: every miss would be infinitely many sd
                    raise doe_error(
                        f"trace {tp} is flat in window_m (sd 0): give the target's sd, the spread between "
                        "repeated tests, as sd",
                        t,
                        tkey + ".sd",
                        path,
                        "trace",
                    )
        if v["mean"] is None or v["sd"] is None:
            raise doe_error("a target needs mean and sd (or a trace to take them from)", t, tkey, path)
        if problem := measure_problem(v["measure"], v["mean"]):
            raise doe_error(problem, t, tkey + ".mean", path, "mean" if "mean" in t else "trace")
        out.append(
            Target(
                v["name"] or f"{v['measure']}@{cond}",
                v["measure"],
                cond,
                v["mean"],
                v["sd"],
                v["n"],
                v["weight"],
                trace,
                win,
                v["tolerance"],
            )
        )
    return out


def _read_trace(tp: Path, col: str, err) -> pd.DataFrame:
    """A recorded trace's columns x_m and ``col`` as numbers, every one finite, at least
    two rows; else ``err(message)`` (a ConfigError naming the doe's target) is raised
    with the trace's file and line."""
    try:
        trace = pd.read_csv(tp, dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        why = "it is empty" if isinstance(exc, pd.errors.EmptyDataError) else str(exc).splitlines()[0]
        raise err(f"trace {tp} is not a readable CSV ({why})") from None
    if "x_m" not in trace or col not in trace:
        raise err(f"trace {tp} needs columns x_m and {col} (it has: {', '.join(trace.columns)})")
    for name in ("x_m", col):
        values = pd.to_numeric(trace[name].str.strip(), errors="coerce")
        bad = ~np.isfinite(values.to_numpy(dtype=float))
        if bad.any():
            i = int(np.argmax(bad))
            raise err(f"trace {tp}:{i + 2}: {name} {trace[name].iloc[i]!r} is not a finite number")
        trace[name] = values
    if len(trace) < 2:
        raise err(f"trace {tp} has {len(trace)} row(s) of data; a trace needs at least two")
    for name in trace.columns.difference(["x_m", col]):  # Fy_N, ...: numbers where they are
        trace[name] = pd.to_numeric(trace[name], errors="coerce")
    return trace


def check_measures(targets: list[Target], raw_t: Any, test: str, path: Path) -> None:
    known = MEASURES_BY_TEST[test]
    for i, t in enumerate(targets):
        if t.measure not in known:
            raise doe_error(
                f"'{t.measure}' is not a measure of {with_article(test)} test"
                + did_you_mean(t.measure, known)
                + f"; measures: {', '.join(known)}",
                raw_t[i],
                f"targets[{i}].measure",
                path,
                "measure",
            )


def check_fill_weighed(targets: list[Target], raw_t: Any, case: Case, path: Path) -> None:
    """A target on the fill's bulk density needs the deck that weighs it."""
    if case.test != "angle_of_repose" or case["cylinder"]["weigh_fill"]:
        return
    for i, t in enumerate(targets):
        if t.measure.startswith("fill_"):
            raise doe_error(
                f"'{t.measure}' is only measured with cylinder.weigh_fill: true in the case "
                "(or --set cylinder.weigh_fill=true)",
                raw_t[i],
                f"targets[{i}].measure",
                path,
                "measure",
            )


def check_target_names(groups: list[tuple[list[Target], Any, str]], path: Path) -> None:
    """Every target of the doe (fitted and validation) has a name of its own: values are
    kept by name, so two targets of one name would be fitted to one number. ``groups``:
    (targets, their raw list, their doe key) for ``targets`` and ``validation.targets``."""
    seen: dict[str, str] = {}
    for targets, raw_t, key in groups:
        for i, t in enumerate(targets):
            where = f"{key}[{i}]"
            if t.name in seen:
                raise doe_error(
                    f"target name '{t.name}' is already {seen[t.name]}'s: give each target a name of its own",
                    raw_t[i],
                    where + ".name",
                    path,
                    "name",
                )
            seen[t.name] = where


def check_target_windows(
    targets: list[Target], raw_t: Any, base: Case, conditions: dict, path: Path, key: str
) -> None:
    """A target's ``window_m`` is the window its recorded trace is read over; calib takes
    the simulated value over the case's ``measure.window_m``. The two must agree, or the
    target compares unlike stretches of travel."""
    for i, t in enumerate(targets):
        if t.window_m is None:
            continue
        where = f"{key}[{i}].window_m"
        if base.test == "angle_of_repose":
            raise doe_error("a pile has no travel: leave window_m out", raw_t[i], where, path, "window_m")
        case = apply_overrides(base, conditions.get(t.condition) or {})
        cw = case["measure"]["window_m"]
        if cw is None or not np.allclose([float(x) for x in cw], t.window_m, rtol=0, atol=1e-9):
            have = f"[{cw[0]:g}, {cw[1]:g}]" if cw is not None else "none (it takes measure.active_length_m)"
            raise doe_error(
                f"calib takes the simulated {t.measure} over the case's measure.window_m, {have} in "
                f"condition {t.condition}, not over [{t.window_m[0]:g}, {t.window_m[1]:g}]: leave the "
                f"target's window_m out, or set measure.window_m: [{t.window_m[0]:g}, {t.window_m[1]:g}] "
                f"in condition {t.condition}",
                raw_t[i],
                where,
                path,
                "window_m",
            )


def warn_untargeted(
    conditions: dict, targets: list[Target], vconditions: dict, vtargets: list[Target], path: Path
) -> None:
    """A searched doe's condition that no target names runs for nothing said: a fitted
    one at every searched point, a held-out one at the chosen point. Legitimate (a
    prediction where nothing was measured), so warned of with its cost, not refused."""
    named = {t.condition for t in targets}
    vnamed = named | {t.condition for t in vtargets}
    for c in conditions:
        if c not in named:
            warnings.warn(
                f"{path}: condition '{c}' has no target: it runs at every point the search asks, "
                "and is fitted to nothing (add a target on it, or remove it)",
                stacklevel=3,
            )
    for c in vconditions:
        if c not in vnamed:
            warnings.warn(
                f"{path}: validation condition '{c}' has no target: its runs at the chosen point "
                "are reported, and judged against nothing (add one under validation.targets, or "
                "remove it)",
                stacklevel=3,
            )


def warn_wide_margins(targets: list[Target], k: float, path: Path) -> None:
    """A target whose equivalence margin (its tolerance, else k x sd) is as wide as its
    mean declares almost any run within it: a tolerance in another unit, or a k meant for
    another sd. Warned of, since a loose goal may be meant."""
    for t in targets:
        margin = t.margin(k)
        # a vertical or lateral force may sit near 0 and change sign: its margin may well be wider
        if t.measure in MEASURE_LIMITS and MEASURE_LIMITS[t.measure][0] >= 0 and margin >= t.mean:
            warnings.warn(
                f"{path}: target {t.name or t.measure} ({t.measure} {t.mean:g}): its margin ± {margin:g} "
                "is as wide as its mean, so almost any run would be declared within it; is the "
                "tolerance in another unit, or k too large?",
                stacklevel=3,
            )
