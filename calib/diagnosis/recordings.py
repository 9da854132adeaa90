"""Recordings in the three shapes labs keep them, checked and reduced to features.

- **traces**: ``condition, x_m`` (or ``t_s``)``, Fx_N[, Fz_N][, bed|rep]``, one row per
  sample. x_m counts from where the tool touches the bed; samples at x_m < 0 are the
  approach (zero true force), if the lab recorded one.
- **scalar table**: ``condition, observable, mean, sd, n`` (one row per condition and
  observable). The observable is a measure of the case's test with its unit in the
  name (``draught_N``, ``angle_deg``...), or a plain name with a ``unit`` column
  (``angle`` + ``deg``). The older ``mean_N, sd_N`` with ``draught``/``vertical`` is
  read too.
- **per-run table**: one row per pour or pass, a column per measure
  (``run, seed, angle_deg``); ``condition`` may be left out when the doe has one
  condition. calib computes each mean and scatter itself.
"""

from __future__ import annotations

import csv
import math
import re
import warnings
from dataclasses import dataclass, field
from itertools import pairwise
from pathlib import Path

import numpy as np
import pandas as pd

from calib.config import MEASURES_BY_TEST, measure_problem
from calib.diagnosis.catalogue import TOOL_TESTS
from calib.diagnosis.features import FORCE, VALUE, FeatureTable
from calib.doe import Doe
from calib.errors import ConfigError, did_you_mean, with_article

LEGACY_OBSERVABLES = {"draught": "draught_N", "vertical": "vertical_N"}
# per-run columns that identify a row rather than measure something
ID_COLUMNS = {"run", "seed", "rep", "bed", "condition", "date", "operator", "note"}


def observables_of(test: str) -> tuple[str, ...]:
    """The measures a recording may hold for ``test``: values, not their scatter or
    bookkeeping."""
    return tuple(
        m
        for m in MEASURES_BY_TEST[test]
        if not any(s in m for s in ("_sd_", "_se_")) and m not in ("window_m", "samples")
    )


@dataclass
class Recordings:
    """What the lab measured. ``shape`` is 'traces', 'scalar' or 'runs'; ``traces``
    maps condition -> one frame per pass (traces only); ``table`` holds the scalar
    features (scalar and per-run tables)."""

    shape: str
    source: Path
    observables: set[str]
    traces: dict[str, list[pd.DataFrame]] = field(default_factory=dict)
    table: FeatureTable = field(default_factory=FeatureTable)

    @property
    def conditions(self) -> list[str]:
        return sorted(self.traces) if self.shape == "traces" else self.table.conditions()

    @property
    def has_vertical(self) -> bool:
        return "vertical_N" in self.observables


def load_recordings(path: str | Path, doe: Doe) -> Recordings:
    """Read and check a recordings CSV against ``doe`` (its conditions and its test's
    measures). Every problem is a ConfigError naming the file, row and column."""
    path = Path(path)
    if path.is_dir():
        raise ConfigError("is a folder; give the recordings CSV file", path)
    if not path.is_file():
        raise ConfigError("recordings file not found", path)
    try:
        lines = _same_width(path)
        # index_col=False: a row with a field too many is never read as an index
        df = pd.read_csv(path, index_col=False)
    except (pd.errors.EmptyDataError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise ConfigError(f"not a readable CSV table ({str(exc).splitlines()[0]})", path, 1) from None
    if df.empty:
        raise ConfigError("no rows: the file holds a header at most", path, 1)
    if len(lines) == len(df):  # pandas skips blank rows: each row's index is made its line - 2,
        df.index = pd.Index([n - 2 for n in lines])  # so that an error's line (index + 2) is the file's
    df.columns = [str(c).strip() for c in df.columns]
    test = doe.case.test
    cols = set(df.columns)
    if "observable" in cols and ({"mean", "mean_N"} & cols):
        return _scalar(df, path, doe, test)
    if "Fx_N" in cols and ({"x_m", "t_s"} & cols):
        return _traces(df, path, doe)
    if set(observables_of(test)) & cols:
        return _runs(df, path, doe, test)
    if hint := _separator_hint(list(df.columns)):
        raise ConfigError(f"the header is one column, {df.columns[0]!r}: {hint}", path, 1)
    raise ConfigError(
        f"recordings need columns of one of three shapes; found {list(df.columns)}. calib reads: "
        "traces (condition, x_m or t_s, Fx_N[, Fz_N, bed]), a scalar table (condition, observable, "
        f"mean, sd, n) or a per-run table with a column per measure ({', '.join(observables_of(test))})",
        path,
        1,
    )


def _separator_hint(header: list[str]) -> str | None:
    """What to do about a header read as one column that holds semicolons or tabs (a
    spreadsheet's 'CSV' in a comma-decimal locale); None for any other header."""
    sep = next((c for c in ";\t" if c in header[0]), None) if len(header) == 1 else None
    if sep is None:
        return None
    return (
        f"the file is separated by {'semicolons' if sep == ';' else 'tabs'}; calib reads commas "
        "(export as CSV with ',' between fields and '.' for decimals)"
    )


def _same_width(path: Path) -> list[int]:
    """Every row has as many fields as the header: a decimal comma (57,3) splits a
    number in two and shifts the columns after it. Returns the file line (1-based) of
    each data row, leaving out blank rows as pandas does."""
    data_lines: list[int] = []
    with path.open(newline="", encoding="utf-8-sig") as f:
        rows = csv.reader(f)
        header = next((r for r in rows if r), None)  # blank lines before it are skipped too
        if not header:
            return data_lines
        for row in rows:
            line = rows.line_num
            if row:
                data_lines.append(line)
            if row and len(row) != len(header):
                comma = any(re.fullmatch(r"-?\d+", a) and re.fullmatch(r"\d+", b) for a, b in pairwise(row))
                hint = " (a decimal comma? write 57.3, not 57,3, or quote the field)" if comma else ""
                if sep := _separator_hint(header):
                    hint = f" ({sep})"
                raise ConfigError(
                    f"{len(row)} fields where the header has {len(header)} ({', '.join(header)}){hint}",
                    path,
                    line,
                )
    return data_lines


def _numbers(df: pd.DataFrame, path: Path, cols: list[str], allow_nan: bool = False) -> None:
    """Convert ``cols`` to numbers in place; a non-number names its row and column."""
    for col in cols:
        values = pd.to_numeric(df[col], errors="coerce")
        bad = df.index[values.isna() & df[col].notna()]
        if len(bad):
            raw = df.loc[bad[0], col]
            hint = " (a decimal comma? write 57.3, not 57,3)" if "," in str(raw) else ""
            raise ConfigError(f"{raw!r} is not a number{hint}", path, int(bad[0]) + 2, col)
        infinite = df.index[np.isinf(values.to_numpy(dtype=float))]
        if len(infinite):
            raw = df.loc[infinite[0], col]
            raise ConfigError(
                f"{raw} is not a finite number (inf, or one past 1e308)", path, int(infinite[0]) + 2, col
            )
        if values.isna().all():
            raise ConfigError("the column holds no values (every one is empty or NaN)", path, 1, col)
        if not allow_nan and values.isna().any():
            i = int(df.index[values.isna()][0])
            raise ConfigError("empty or NaN value: give a number, or leave the row out", path, i + 2, col)
        df[col] = values


def _conditions(df: pd.DataFrame, path: Path, doe: Doe) -> None:
    """The condition column as text, every name defined in the doe (or filled in when
    the doe has a single condition and the column is missing)."""
    known = doe.all_conditions()
    if "condition" not in df:
        if len(known) != 1:
            raise ConfigError(
                f"no condition column, and the doe defines {len(known)} conditions ({', '.join(known)}): "
                "say which row belongs to which",
                path,
                1,
            )
        df["condition"] = next(iter(known))
    if df["condition"].isna().any():  # an empty cell would read as the name 'nan'
        i = int(df.index[df["condition"].isna()][0])
        raise ConfigError("empty value: name the row's condition", path, i + 2, "condition")
    df["condition"] = df["condition"].astype(str).str.strip()
    for i, c in df["condition"].items():
        if c not in known:
            more = did_you_mean(c, known) or f" (the doe defines {', '.join(known)})"
            raise ConfigError(f"condition '{c}' is not in the doe{more}", path, int(i) + 2, "condition")


def _observable(name: str, unit: str | None, test: str, path: Path, row: int) -> str:
    known = observables_of(test)
    name = LEGACY_OBSERVABLES.get(name, name)
    if unit and not name.endswith(f"_{unit}"):
        name = f"{name}_{unit}"
    if name not in known:
        prefix = [m for m in known if m.startswith(name)][:1]  # 'angle' -> 'angle_deg'
        more = did_you_mean(name, known) or (f" (did you mean '{prefix[0]}'?)" if prefix else "")
        raise ConfigError(
            f"'{name}' is no measure of {with_article(test)} test{more}; name the unit in the observable "
            f"({', '.join(known)}) or give a unit column",
            path,
            row,
            "observable",
        )
    return name


def _scalar(df: pd.DataFrame, path: Path, doe: Doe, test: str) -> Recordings:
    mean, sd = ("mean", "sd") if "mean" in df else ("mean_N", "sd_N")
    missing = [c for c in ("condition", mean, sd, "n") if c not in df]
    if missing:
        raise ConfigError(
            f"a scalar table needs columns condition, observable, mean, sd, n; missing {missing}", path, 1
        )
    allowed = {"condition", "observable", mean, sd, "n", "unit", *ID_COLUMNS}
    if unknown := [c for c in df.columns if c not in allowed]:  # a typo'd column, silently unread
        raise ConfigError(
            f"column '{unknown[0]}' is not one a scalar table has"
            f"{did_you_mean(unknown[0], sorted(allowed))}: condition, observable, {mean}, {sd}, n "
            f"(and unit, {', '.join(sorted(ID_COLUMNS - {'condition'}))})",
            path,
            1,
            unknown[0],
        )
    _numbers(df, path, [mean, sd, "n"])
    _conditions(df, path, doe)
    table = FeatureTable()
    seen = set()
    for i, row in df.iterrows():
        line = int(i) + 2
        unit = str(row["unit"]).strip() if "unit" in df and pd.notna(row["unit"]) else None
        obs = _observable(str(row["observable"]).strip(), unit, test, path, line)
        if row[sd] < 0:
            raise ConfigError(f"sd {row[sd]} is negative: a scatter is >= 0", path, line, sd)
        if problem := measure_problem(obs, float(row[mean])):
            raise ConfigError(problem, path, line, mean)
        if row["n"] < 1 or row["n"] != int(row["n"]):
            raise ConfigError(
                f"n {row['n']}: a mean needs at least one measurement (a whole number >= 1)", path, line, "n"
            )
        if row["n"] > 1 and row[sd] == 0:
            raise ConfigError("sd 0 over several measurements: give the measured scatter", path, line, sd)
        if row["n"] == 1 and row[sd] > 0:  # no degrees of freedom: a scatter of one is not read
            warnings.warn(
                f"{path}:{line}: sd {row[sd]:g} with n 1 is not used (a scatter needs 2 or more "
                "measurements; the simulated seeds' scatter stands in); if it was measured over "
                "repeats, give their number as n",
                stacklevel=2,
            )
        key = (row["condition"], obs, "steady" if obs in FORCE else VALUE)
        if key in seen:
            raise ConfigError(f"{key[0]} / {obs} is given twice", path, line, "observable")
        seen.add(key)
        table.summary[key] = (float(row[mean]), float(row[sd]) if row["n"] > 1 else math.nan, int(row["n"]))
    return Recordings("scalar", path, {k[1] for k in table.summary}, table=table)


def _runs(df: pd.DataFrame, path: Path, doe: Doe, test: str) -> Recordings:
    measures = [c for c in df.columns if c in observables_of(test)]
    unknown = [c for c in df.columns if c not in measures and c not in ID_COLUMNS]
    if unknown:
        known = observables_of(test)
        raise ConfigError(
            f"column '{unknown[0]}' is neither a measure of {with_article(test)} test{did_you_mean(unknown[0], known)} nor one of {sorted(ID_COLUMNS)}",
            path,
            1,
            unknown[0],
        )
    _numbers(df, path, measures, allow_nan=True)
    _conditions(df, path, doe)
    table = FeatureTable()
    rep = "run" if "run" in df else "seed" if "seed" in df else None
    if rep is not None:
        dup = df.duplicated(["condition", rep])
        if dup.any():
            i = int(df.index[dup][0])
            raise ConfigError(
                f"{rep} {df.loc[i, rep]} appears twice at condition {df.loc[i, 'condition']}: one row per pour or pass",
                path,
                i + 2,
                rep,
            )
    for i, row in df.iterrows():
        for m in measures:
            if math.isfinite(row[m]) and (problem := measure_problem(m, float(row[m]))):
                raise ConfigError(problem, path, int(i) + 2, m)
        feats = {
            (m, "steady" if m in FORCE else VALUE): float(row[m]) for m in measures if math.isfinite(row[m])
        }
        table.add(row["condition"], str(row[rep]) if rep else str(i), feats)
    for key, vals in table.values.items():
        if len(vals) < 2:
            raise ConfigError(
                f"{key[1]} at condition {key[0]} has {len(vals)} usable row(s): a per-run table needs at least "
                "two per condition to give a scatter (or write a scalar table with the sd you know)",
                path,
                None,
                key[1],
            )
    return Recordings("runs", path, set(measures), table=table)


#: columns that tell a trace's passes apart, the first one present counts
PASS_COLUMNS = ("bed", "rep", "pass", "run")


def _traces(df: pd.DataFrame, path: Path, doe: Doe) -> Recordings:
    if doe.case.test not in TOOL_TESTS:
        raise ConfigError(
            f"force traces, but the doe's case is {with_article(doe.case.test)} test: give a per-run or a "
            "scalar table of its measures",
            path,
            1,
        )
    allowed = {"x_m", "t_s", "Fx_N", "Fz_N", *PASS_COLUMNS, *ID_COLUMNS}
    if unknown := [c for c in df.columns if c not in allowed]:  # Fz for Fz_N: the vertical unread
        raise ConfigError(
            f"column '{unknown[0]}' is not one a force trace has{did_you_mean(unknown[0], sorted(allowed))}: "
            f"condition, x_m or t_s, Fx_N, Fz_N (forces in N), and {', '.join(PASS_COLUMNS)} to tell passes apart",
            path,
            1,
            unknown[0],
        )
    _numbers(df, path, [c for c in ("x_m", "t_s", "Fx_N", "Fz_N") if c in df])
    _conditions(df, path, doe)
    rep = next((c for c in PASS_COLUMNS if c in df), None)
    df["rep"] = df[rep].astype(str) if rep else "1"
    in_time = "x_m" not in df  # the travel comes from t_s x the condition's tool speed
    speed = {c: doe.case_for(c, {}, 1)["tool"]["speed_m_s"] for c in df.condition.unique()}
    if "x_m" in df and "t_s" in df:
        _check_travel_in_time(df, path, speed)
    if in_time:
        df["x_m"] = df.t_s * df.condition.map(speed)
    if "t_s" not in df:
        df["t_s"] = df.x_m / df.condition.map(speed)
    _check_passes(df, path, doe, rep, speed if in_time else None)
    traces = {
        c: [g.sort_values("x_m").reset_index(drop=True) for _, g in d.groupby("rep")]
        for c, d in df.groupby("condition")
    }
    obs = {"draught_N"} | ({"vertical_N"} if "Fz_N" in df else set())
    return Recordings("traces", path, obs, traces=traces)


#: how far a trace's x_m over t_s may run from its condition's tool speed, as a fraction
TRAVEL_SPEED_TOLERANCE = 0.1


def _check_travel_in_time(df: pd.DataFrame, path: Path, speed: dict[str, float]) -> None:
    """A trace giving both x_m and t_s: x_m is read, and t_s (the sensor's lag) must be the
    same travel in time, at the condition's tool speed (m/s) within TRAVEL_SPEED_TOLERANCE."""
    for (c, _), d in df.groupby(["condition", "rep"]):  # a logger's clock may run on between passes
        if d.t_s.nunique() < 2:
            continue
        rate = float(np.polyfit(d.t_s, d.x_m, 1)[0])
        if abs(rate - speed[c]) > TRAVEL_SPEED_TOLERANCE * speed[c]:
            raise ConfigError(
                f"x_m and t_s of condition {c} disagree: x_m over t_s runs at {rate:.3g} m/s, the "
                f"condition's tool at {speed[c]:g} m/s; is one in other units? give one of them "
                "(calib makes the other from the tool speed)",
                path,
                1,
                "t_s",
            )


def _check_passes(
    df: pd.DataFrame, path: Path, doe: Doe, rep: str | None, speed: dict[str, float] | None = None
) -> None:
    """Each pass of a trace file is one pass: no x_m twice in it (two passes merged for
    want of a pass column), travel within the bin (x in mm?), and a draught that resists
    the travel (a load cell wired the other way). ``speed``: each condition's tool speed
    (m/s) when x_m was made from t_s, so an error names the column the file has."""
    dup = df.duplicated(["condition", "rep", "x_m"])
    if dup.any():
        i = int(df.index[dup][0])
        tell = f" ({rep} {df.loc[i, 'rep']})" if rep else ""
        col = "t_s" if speed is not None else "x_m"  # the column the file has
        raise ConfigError(
            f"{col} {df.loc[i, col]:g} appears twice in one pass of condition {df.loc[i, 'condition']}{tell}: "
            f"two passes in one? give each its own value in a column {' or '.join(PASS_COLUMNS)}",
            path,
            i + 2,
            col,
        )
    for c, d in df.groupby("condition"):
        length = float(doe.case_for(c, {}, 1)["bin"]["length_m"])
        if d.x_m.max() > 2 * length and speed is not None:
            raise ConfigError(
                f"t_s reaches {d.t_s.max():g} s at condition {c}: at its tool speed of {speed[c]:g} m/s that is "
                f"{d.x_m.max():g} m of travel, beyond the simulated {length:g} m bin. Keep the rows of the "
                "stretch the bin simulates (t_s in seconds from where the tool touches the bed), or "
                "lengthen bin.length_m",
                path,
                None,
                "t_s",
            )
        if d.x_m.max() > 2 * length:
            raise ConfigError(
                f"x_m reaches {d.x_m.max():g} at condition {c}, beyond the {length:g} m bin: x_m is in metres "
                "(from where the tool touches the bed), not millimetres",
                path,
                None,
                "x_m",
            )
        pulled = d[d.x_m >= 0].Fx_N
        if len(pulled) and pulled.mean() < 0:
            raise ConfigError(
                f"the draught at condition {c} averages {pulled.mean():.3g} N: calib takes Fx_N as positive "
                "when the soil resists the tool; flip its sign",
                path,
                None,
                "Fx_N",
            )
