#!/usr/bin/env python3
"""Calibration efficiency at equal budgets: calib against its peers on the same LIGGGHTS deck.

Problems (one small lifting-cylinder pile deck, 600 spheres of 8 mm, ~8 s a run here):
- ``pile_mu_r``: one parameter, one target. mu_r in [0.02, 0.5] (mu_s fixed at 0.6)
  against the angle of repose.
- ``pile_two``: two parameters, two targets, so the answer is a point. (mu_s, mu_r)
  against the angle and the settled fill's bulk density (what a lab weighs before the lift).
The targets are a "lab": the deck at mu_s 0.6, mu_r 0.2 on 8 seeds no method sees; its
per-pour sd is the target sd. Tolerances: 1.0 deg, 15 kg/m3.

Methods: calib's surrogate and trial-and-error (campaigns, nested budgets by resuming the
same store), ACCES and GrainLearning at their documented defaults (bench/peers.py; ACCES's
CMA-ES needs two parameters or more), and a plain Latin hypercube of the budget's size,
best-of (the naive floor). Every started run counts, a method's own verification included.

Protocol: for each problem, method and optimiser seed, the method's incumbent (the point it
would report) after 8, 16, 32 ... runs is verified on the same 5 fresh seeds. Reported per
budget: the median and quartiles of the verified error (per target, and the worst target in
units of its tolerance) and the success rate (every target within its tolerance); for the
methods that declare, the runs to their declaration.

Output (``--out``, default results/bench/calibration): runs.csv (every simulation),
incumbents.csv, summary.md, error_vs_budget.png, command.json. Evaluations are cached
(cache.jsonl) so an interrupted bench resumes.

Usage: python bench/calibration_efficiency.py [--problems pile_mu_r,pile_two]
       [--methods surrogate,trial_and_error,acces,grainlearning,lhs] [--seeds 5]
       [--budgets 8,16,32] [--jobs 2] [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shutil
import statistics
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT_DIR = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT_DIR))

from calib.campaign import Campaign  # noqa: E402
from calib.config import load_case  # noqa: E402
from calib.doe import Doe  # noqa: E402
from calib.resources import cases_dir  # noqa: E402
from calib.simulation import simulate  # noqa: E402
from calib.space import Parameter, Target  # noqa: E402

#: the pile deck every method runs (smoke/aor.yaml, shrunk)
PILE = {
    "particles.count": 600,
    "cylinder.fill_height_m": 0.10,
    "cylinder.settle_s": 0.25,
    "cylinder.lift_height_m": 0.05,
    "cylinder.lift_speed_m_s": 0.1,
    "cylinder.rest_s": 0.15,
    "cylinder.weigh_fill": True,  # fill_bulk_density_kg_m3, pile_two's second target
}
TRUTH = {"mu_s": 0.6, "mu_r": 0.2}
TRUTH_SEEDS = tuple(range(49101, 49109))  # the "lab": 8 pours no method sees
VERIFY_SEEDS = tuple(range(49001, 49006))  # 5 fresh seeds, the same for every incumbent
PEER_STRIDE = 100_000  # bench/peers.py: run_id = seed * stride + k


@dataclass(frozen=True)
class Goal:
    """One target: a measure, its tolerance (the equivalence margin) and unit."""

    measure: str
    tolerance: float
    unit: str


@dataclass(frozen=True)
class Problem:
    name: str
    params: tuple[tuple[str, float, float], ...]  # (name, low, high)
    fixed: dict[str, float]
    goals: tuple[Goal, ...]
    design_runs: int  # calib surrogate's Latin-hypercube start


METHODS = ("surrogate", "trial_and_error", "acces", "grainlearning", "lhs", "surrogate_model")
#: calib methods: a campaign's optimiser kind and its settings
CALIB_METHODS = {
    # the seeds-alone rule, as measured on 2026-12-15 (then verifying 3 -> 6 -> 12 seeds)
    "surrogate": ("surrogate", {"equivalence": "seeds"}),
    "surrogate_model": ("surrogate", {"equivalence": "model"}),
    "trial_and_error": ("trial_and_error", {}),
}
ANGLE = Goal("angle_deg", 1.0, "deg")
DENSITY = Goal("fill_bulk_density_kg_m3", 15.0, "kg/m3")
PROBLEMS = {
    "pile_mu_r": Problem("pile_mu_r", (("mu_r", 0.02, 0.5),), {"mu_s": 0.6}, (ANGLE,), 3),
    "pile_two": Problem("pile_two", (("mu_s", 0.2, 1.0), ("mu_r", 0.02, 0.5)), {}, (ANGLE, DENSITY), 5),
}


# --------------------------------------------------------------------------- evaluations


class Evaluations:
    """Every pile run of the bench, cached by (point, seed) in ``cache.jsonl``."""

    def __init__(self, root: Path):
        self.root = root
        self.path = root / "cache.jsonl"
        self.lock = threading.Lock()
        self.values: dict[str, dict[str, float]] = {}
        if self.path.is_file():
            for line in self.path.read_text().splitlines():
                r = json.loads(line)
                self.values[r["key"]] = r["measures"]

    @staticmethod
    def key(point: dict[str, float], seed: int) -> str:
        return json.dumps({"p": {k: float(f"{v:.10g}") for k, v in sorted(point.items())}, "s": seed})

    def measure(self, point: dict[str, float], seed: int) -> dict[str, float]:
        """The pile's scalar measures at ``point`` (all parameters) and ``seed``."""
        k = self.key(point, seed)
        with self.lock:
            if k in self.values:
                return self.values[k]
        case = load_case(cases_dir() / "smoke/aor.yaml").with_values(
            {**PILE, **point, "particles.seed": seed}
        )
        out = (
            Path(tempfile.gettempdir()) / "calib-bench-calibration-runs" / f"{abs(hash(k))}"
        )  # deleted after
        res = simulate(case, out)
        m = (
            {g.measure: float(res.measures.get(g.measure, math.nan)) for g in (ANGLE, DENSITY)}
            if res.ok
            else {}
        )
        shutil.rmtree(out, ignore_errors=True)
        with self.lock:
            self.values[k] = m
            with self.path.open("a") as f:
                f.write(json.dumps({"key": k, "measures": m}) + "\n")
        return m


EVALS: Evaluations | None = None
LAB: dict[str, tuple[float, float]] = {}  # measure -> (mean, sd)
#: where the cache lives; set for the peers' own processes (ACCES runs each evaluation in
#: a script of its own, and imports this module afresh)
OUT_ENV = "CALIB_BENCH_CALIBRATION_OUT"


def _evals() -> Evaluations:
    global EVALS
    if EVALS is None:
        EVALS = Evaluations(Path(os.environ[OUT_ENV]))
    return EVALS


def lab_targets(evals: Evaluations) -> dict[str, tuple[float, float]]:
    """Mean and per-pour sd of each measure at the truth point over TRUTH_SEEDS."""
    runs = [evals.measure(TRUTH, s) for s in TRUTH_SEEDS]
    out = {}
    for g in (ANGLE, DENSITY):
        v = np.array([r.get(g.measure, math.nan) for r in runs], dtype=float)
        v = v[np.isfinite(v)]
        out[g.measure] = (float(v.mean()), float(v.std(ddof=1)))
    return out


def _peer_seed(run_id: int) -> int:
    return 1 + run_id % 49000


def _peer_run(problem: Problem, params: dict[str, float], run_id: int) -> list[float]:
    m = _evals().measure({**problem.fixed, **params}, _peer_seed(run_id))
    return [m.get(g.measure, math.nan) for g in problem.goals]


def peer_pile_mu_r(params: dict[str, float], run_id: int) -> list[float]:
    """bench/peers.py's ``evaluate`` for pile_mu_r: one pile run, one value per goal."""
    return _peer_run(PROBLEMS["pile_mu_r"], params, run_id)


def peer_pile_two(params: dict[str, float], run_id: int) -> list[float]:
    """bench/peers.py's ``evaluate`` for pile_two."""
    return _peer_run(PROBLEMS["pile_two"], params, run_id)


# --------------------------------------------------------------------------- methods


@dataclass
class Trace:
    """What one method did for one optimiser seed: its runs and its incumbent per budget."""

    runs: list[dict] = field(default_factory=list)  # {index, phase, params, measures}
    incumbents: dict[int, dict[str, float]] = field(default_factory=dict)  # budget -> point
    started: dict[int, int] = field(default_factory=dict)  # budget -> runs started by then
    declared_at: int | None = None
    note: str = ""


def objective(problem: Problem, m: dict[str, float]) -> float:
    """Mean squared z over the goals (the target sd as the scale); inf if any is missing."""
    z = [(m.get(g.measure, math.nan) - LAB[g.measure][0]) / LAB[g.measure][1] for g in problem.goals]
    return float(np.mean(np.square(z))) if all(math.isfinite(x) for x in z) else math.inf


def calib_doe(problem: Problem, method: str, seed: int, budget: int, out: Path, jobs: int) -> Doe:
    kind, settings = CALIB_METHODS[method]
    case = load_case(cases_dir() / "smoke/aor.yaml").with_values({**PILE, **problem.fixed})
    params = [
        Parameter(n, n, bounds=(lo, hi), start=(lo + hi) / 2, step=(hi - lo) / 5)
        for n, lo, hi in problem.params
    ]
    targets = [
        Target(
            f"{g.measure}@pile",
            g.measure,
            "pile",
            LAB[g.measure][0],
            LAB[g.measure][1],
            len(TRUTH_SEEDS),
            tolerance=g.tolerance,
        )
        for g in problem.goals
    ]
    return Doe(
        source=out / "doe.yaml",
        name=f"{problem.name}-{method}-{seed}",
        case=case,
        parameters=params,
        conditions={"pile": {}},
        targets=targets,
        design={
            "kind": "lhs" if kind == "surrogate" else "none",
            "runs": problem.design_runs,
            "levels": 3,
            "table": None,
            "seed": seed,
        },
        optimiser={
            "kind": kind,
            "replicates": 1,
            "verify_replicates": 3,
            "max_verify_replicates": 12,
            "seed": seed,
            "batch": jobs,
            "settings": settings,
        },
        budget=budget,
        tolerance=2.0,
        jobs=jobs,
        np=1,
    )


def run_calib(problem: Problem, kind: str, seed: int, budgets: list[int], work: Path, jobs: int) -> Trace:
    """A calib campaign per budget on one store: a larger budget resumes the smaller one,
    so its first runs are the same runs (the optimiser is deterministic given its data)."""
    tr = Trace()
    for b in budgets:
        doe = calib_doe(problem, kind, seed, b, work, jobs)
        res = Campaign(doe, work, jobs=jobs, quiet=True).run()
        tr.incumbents[b] = {k: float(v) for k, v in (res.best_point or {}).items()}
        tr.started[b] = min(res.total, b)  # a replayed store may hold runs past b
        if res.declared is not None and tr.declared_at is None:
            tr.declared_at = res.declared.runs_used
    for i, r in enumerate(res.records):
        tr.runs.append(
            {
                "index": i,
                "phase": r.phase,
                "params": {k: float(v) for k, v in r.params.items()},
                "seed": r.replicate,
                "measures": {g.measure: r.measures.get(g.measure) for g in problem.goals} if r.ok else {},
            }
        )
    return tr


def run_peer(problem: Problem, method: str, seed: int, budgets: list[int], work: Path, jobs: int) -> Trace:
    """One peer run capped at the largest budget; the incumbent at a smaller budget is what
    the same run reported after that many runs (both peers are deterministic given seed)."""
    import peers  # bench/peers.py

    res = getattr(peers, method)(
        f"bench.calibration_efficiency:peer_{problem.name}",
        [tuple(p) for p in problem.params],
        [LAB[g.measure][0] for g in problem.goals],
        [LAB[g.measure][1] for g in problem.goals],
        seed + 1,
        work,
        max_runs=max(budgets),
        slots=jobs,
    )
    tr = Trace(note=res.note)
    for b in budgets:
        before = [pt for n, pt in res.history if n <= b]
        tr.incumbents[b] = before[-1] if before else {}
        tr.started[b] = min(b, res.runs)
    if res.declared:
        tr.declared_at = res.runs
    for f in sorted((work / f"{method}_evals").glob("eval_*.json")):
        r = json.loads(f.read_text())
        vals = r.get("value") or []
        tr.runs.append(
            {
                "index": r["index"],
                "phase": "search",
                "params": r["params"],
                "seed": _peer_seed(r["run_id"]),
                "measures": {g.measure: v for g, v in zip(problem.goals, vals, strict=False)},
            }
        )
    return tr


def run_lhs(problem: Problem, seed: int, budgets: list[int], jobs: int) -> Trace:
    """A Latin hypercube of each budget's size (its own design), best-of by objective."""
    from concurrent.futures import ThreadPoolExecutor

    from scipy.stats import qmc

    evals = _evals()
    tr = Trace()
    for b in budgets:
        u = qmc.LatinHypercube(d=len(problem.params), seed=seed * 1000 + b).random(b)
        pts = [
            {n: float(lo + x * (hi - lo)) for (n, lo, hi), x in zip(problem.params, row, strict=True)}
            for row in u
        ]
        seeds = [_peer_seed((seed + 1) * PEER_STRIDE + 50_000 + b * 100 + k) for k in range(b)]
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            ms = list(
                pool.map(
                    lambda ps: evals.measure({**problem.fixed, **ps[0]}, ps[1]), zip(pts, seeds, strict=True)
                )
            )
        objs = [objective(problem, m) for m in ms]
        tr.incumbents[b] = pts[int(np.argmin(objs))]
        tr.started[b] = b
        for k, (p, s, m) in enumerate(zip(pts, seeds, ms, strict=True)):
            tr.runs.append({"index": k, "phase": f"lhs{b}", "params": p, "seed": s, "measures": m})
    return tr


# --------------------------------------------------------------------------- verification


def verify(problem: Problem, point: dict[str, float], jobs: int) -> dict[str, float]:
    """Mean of each goal's measure at ``point`` over VERIFY_SEEDS."""
    from concurrent.futures import ThreadPoolExecutor

    evals = _evals()
    if not point:
        return {}
    full = {**problem.fixed, **point}
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        ms = list(pool.map(lambda s: evals.measure(full, s), VERIFY_SEEDS))
    out = {}
    for g in problem.goals:
        v = np.array([m.get(g.measure, math.nan) for m in ms], dtype=float)
        out[g.measure] = float(np.nanmean(v)) if np.isfinite(v).any() else math.nan
    return out


# --------------------------------------------------------------------------- output


def write_rows(path: Path, rows: list[dict]) -> None:
    if not rows:
        return
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def _q(v: list[float]) -> str:
    v = [x for x in v if math.isfinite(x)]
    if not v:
        return "n/a"
    a = np.percentile(v, [25, 50, 75])
    return f"{a[1]:.2f} [{a[0]:.2f}, {a[2]:.2f}]"


def summary(inc: list[dict], problems: list[str], methods: list[str], budgets: list[int], metas: dict) -> str:
    lines = ["# Calibration efficiency at equal budgets", ""]
    for p, meta in metas.items():
        lines.append(
            f"- {p}: "
            + ", then ".join(f"`{c}`" for c in meta.get("commands", [meta["command"]]))
            + f", {meta['wall_min']:.0f} min of wall time in all with {meta['jobs']} "
            f"LIGGGHTS process(es) at a time, {meta['seeds']} optimiser seeds per method"
        )
    lines += [
        "",
        f"Every incumbent is verified on the same {len(VERIFY_SEEDS)} fresh seeds "
        f"({VERIFY_SEEDS[0]}-{VERIFY_SEEDS[-1]}); no method saw them. Every run a method started "
        "counts against its budget, its own verification included.",
        "",
        "The lab: the deck at "
        + ", ".join(f"{k} {v}" for k, v in TRUTH.items())
        + f" over {len(TRUTH_SEEDS)} seeds: "
        + "; ".join(f"{m} {mu:.4g} +- {sd:.3g} (sd)" for m, (mu, sd) in LAB.items()),
        "",
        "Error: |verified mean - target| per target; *worst/tol* is the largest over the targets in "
        "units of each target's tolerance (angle 1.0 deg, bulk density 15 kg/m3). Success: every "
        "target within its tolerance. Median [quartiles] over optimiser seeds.",
    ]
    for p in problems:
        pr = PROBLEMS[p]
        lines += [
            "",
            f"## {p}: "
            + ", ".join(n for n, _, _ in pr.params)
            + " against "
            + ", ".join(g.measure for g in pr.goals),
            "",
        ]
        floor = truth_floor(pr)
        lines += [
            "The floor: the lab's own point, verified the same way, misses by "
            + ", ".join(f"{floor[g.measure]:.2f} {g.unit}" for g in pr.goals)
            + " (the lab's mean is itself a sample of 8 pours, the verification of 5). No method "
            "can be expected to verify closer than that on these seeds.",
            "",
        ]
        head = "| budget | method | n | worst/tol | " + " | ".join(
            f"{g.measure} error ({g.unit})" for g in pr.goals
        )
        lines += [head + " | success |", "|" + "---|" * (5 + len(pr.goals))]
        for b in budgets:
            for m in methods:
                rs = [r for r in inc if r["problem"] == p and r["method"] == m and r["budget"] == b]
                if not rs:
                    continue
                errs = " | ".join(_q([r[f"error_{g.measure}"] for r in rs]) for g in pr.goals)
                ok = sum(bool(r["success"]) for r in rs)
                lines.append(
                    f"| {b} | {m} | {len(rs)} | {_q([r['worst_over_tol'] for r in rs])} | {errs} | {ok}/{len(rs)} |"
                )
        lines += [
            "",
            "Runs to the method's own declaration within the largest budget, and how many of those "
            "declarations held on the fresh seeds (declared and verified):",
            "",
        ]
        for m in methods:
            # each method at the largest budget it was run to (a peer may not have been extended)
            mb = max((r["budget"] for r in inc if r["problem"] == p and r["method"] == m), default=0)
            rs = [r for r in inc if r["problem"] == p and r["method"] == m and r["budget"] == mb]
            d = [r for r in rs if r["declared_at"] not in (None, "")]
            ok = [r for r in d if r["success"]]
            if rs:
                med = f"{statistics.median(r['declared_at'] for r in d):.0f}" if d else "n/a"
                med_ok = f"{statistics.median(r['declared_at'] for r in ok):.0f}" if ok else "n/a"
                # over all seeds: a seed that never reached a declaration that held counts
                # as beyond the budget (censored), so a method that declares fast and wrong
                # does not look fast
                reach = [r["declared_at"] if r in ok else math.inf for r in rs]
                med_all = statistics.median(reach)
                med_all = f"{med_all:.0f}" if math.isfinite(med_all) else f"> {mb}"
                lines.append(
                    f"- {m} (within {mb} runs): {len(d)}/{len(rs)} declared (median {med} runs); {len(ok)}/{len(rs)} declared "
                    f"and verified (median {med_ok} runs over those; over all {len(rs)} seeds, with a seed "
                    f"that got none counted as beyond the budget: {med_all})"
                )
        notes = (
            ["ACCES: its CMA-ES needs two parameters or more"]
            if len(pr.params) < 2 and "acces" in methods
            else []
        )
        if notes:
            lines += ["", "Not run: " + "; ".join(notes)]
    return "\n".join(lines) + "\n"


def plot(inc: list[dict], problems: list[str], methods: list[str], budgets: list[int], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(problems), figsize=(5.5 * len(problems), 4), squeeze=False)
    for ax, p in zip(axes[0], problems, strict=True):
        for j, m in enumerate(methods):
            med, lo, hi, bs = [], [], [], []
            for b in budgets:
                v = [
                    r["worst_over_tol"]
                    for r in inc
                    if r["problem"] == p and r["method"] == m and r["budget"] == b
                ]
                v = [x for x in v if math.isfinite(x)]
                if v:
                    q = np.percentile(v, [25, 50, 75])
                    bs.append(b * (1 + 0.03 * (j - len(methods) / 2)))
                    lo.append(q[1] - q[0])
                    med.append(q[1])
                    hi.append(q[2] - q[1])
            if bs:
                # one colour per method in every panel
                color = f"C{METHODS.index(m)}" if m in METHODS else None
                ax.errorbar(bs, med, yerr=[lo, hi], marker="o", capsize=3, label=m, color=color)
        ax.axhline(1.0, color="k", lw=0.8, ls="--")
        ax.set_xscale("log", base=2)
        ax.set_xticks(budgets, [str(b) for b in budgets])
        ax.set_xlabel("budget (runs started)")
        ax.set_ylabel("verified error / tolerance (worst target)")
        ax.set_title(p)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# --------------------------------------------------------------------------- main


def bench_problem(p: str, methods: list[str], budgets: list[int], args: argparse.Namespace) -> None:
    """Every method on one problem; state_<p>.json keeps each finished method-seed, so an
    interrupted bench goes on where it stopped."""
    pr = PROBLEMS[p]
    t0 = time.monotonic()
    state = args.out / f"state_{p}.json"
    done = {(r["method"], r["seed"]): r for r in json.loads(state.read_text())} if state.is_file() else {}
    before = dict(done)
    if args.extend:
        # an entry of this invocation's methods measured at fewer budgets runs again: a calib
        # campaign resumes its store (its first runs are not repeated), a peer replays its
        # cached evaluations, and only the runs past its old largest budget are new
        done = {
            k: r
            for k, r in done.items()
            if k[0] not in methods or set(budgets) <= {i["budget"] for i in r["incumbents"]}
        }
    skipped = (
        ["acces (its CMA-ES needs two parameters or more)"]
        if len(pr.params) < 2 and "acces" in methods
        else []
    )
    # seeds outside, methods inside: an interrupted bench has the same seeds of every method
    for seed in range(args.seeds):
        for m in methods:
            if (m, seed) in done or (m == "acces" and len(pr.params) < 2):
                continue
            work = args.work / p / f"{m}_{seed}"
            t1 = time.monotonic()
            resume = args.extend and m in CALIB_METHODS and (m, seed) in before
            if not resume:
                shutil.rmtree(work, ignore_errors=True)
            work.mkdir(parents=True, exist_ok=True)
            if m in CALIB_METHODS:
                tr = run_calib(pr, m, seed, budgets, work, args.jobs)
            elif m == "lhs":
                tr = run_lhs(pr, seed, budgets, args.jobs)
            else:
                tr = run_peer(pr, m, seed, budgets, work, args.jobs)
            rows = [
                {
                    "problem": p,
                    "method": m,
                    "opt_seed": seed,
                    "run_index": r["index"],
                    "phase": r["phase"],
                    "seed": r["seed"],
                    **{f"param_{k}": v for k, v in r["params"].items()},
                    **dict(r["measures"].items()),
                }
                for r in tr.runs
            ]
            # an extended entry keeps its measured rows: a resumed store holds runs past a
            # small budget, so its incumbent there would not be the one the budget had
            old = {i["budget"]: i for i in before[(m, seed)]["incumbents"]} if (m, seed) in before else {}
            incs = [old.get(b) or incumbent_row(pr, m, seed, b, tr, args.jobs) for b in budgets]
            done[(m, seed)] = {
                "method": m,
                "seed": seed,
                # an extended entry's cost includes what it cost before
                "wall_s": time.monotonic()
                - t1
                + (before[(m, seed)]["wall_s"] if (m, seed) in before else 0.0),
                "runs": rows,
                "incumbents": incs,
            }
            state.write_text(json.dumps(list(done.values()), default=str))
            print(
                f"{p} {m} seed {seed}: {time.monotonic() - t1:.0f} s, worst/tol by budget "
                + ", ".join(f"{r['budget']}: {r['worst_over_tol']:.2f}" for r in incs)
                + f", declared at {tr.declared_at}",
                flush=True,
            )
    recs = list(done.values())
    write_rows(args.out / f"runs_{p}.csv", [r for rec in recs for r in rec["runs"]])
    write_rows(args.out / f"incumbents_{p}.csv", [r for rec in recs for r in rec["incumbents"]])
    cmd = args.out / f"command_{p}.json"
    before = json.loads(cmd.read_text()) if cmd.is_file() else {}
    command = "python bench/calibration_efficiency.py " + " ".join(sys.argv[1:])
    meta = {
        "command": command,
        # every invocation that added to these rows, in order
        "commands": [*before.get("commands", [before["command"]] if "command" in before else []), command],
        # summed over invocations, so an interrupted and resumed bench reports its whole cost
        "wall_min": before.get("wall_min", 0.0) + (time.monotonic() - t0) / 60,
        "done": [f"{r['method']}:{r['seed']}" for r in recs],
        "method_seed_wall_min": {f"{r['method']}:{r['seed']}": round(r["wall_s"] / 60, 2) for r in recs},
        "jobs": args.jobs,
        "seeds": args.seeds,
        "budgets": budgets,
        "skipped": skipped,
        "lab": LAB,
    }
    cmd.write_text(json.dumps(meta, indent=1))


def incumbent_row(pr: Problem, m: str, seed: int, b: int, tr: Trace, jobs: int) -> dict:
    """The incumbent at budget ``b``, verified on VERIFY_SEEDS."""
    pt = tr.incumbents.get(b, {})
    ver = verify(pr, pt, jobs)
    errs = {g.measure: abs(ver.get(g.measure, math.nan) - LAB[g.measure][0]) for g in pr.goals}
    worst = max(errs[g.measure] / g.tolerance for g in pr.goals)
    return {
        "problem": pr.name,
        "method": m,
        "seed": seed,
        "budget": b,
        "runs_started": tr.started.get(b),
        "declared_at": tr.declared_at if tr.declared_at is not None and tr.declared_at <= b else None,
        **{f"param_{k}": v for k, v in pt.items()},
        **{f"verified_{k}": v for k, v in ver.items()},
        **{f"error_{k}": v for k, v in errs.items()},
        "worst_over_tol": worst if math.isfinite(worst) else math.inf,
        "success": bool(math.isfinite(worst) and worst <= 1.0),
        "note": tr.note,
    }


def reguess(p: str, budgets: list[int], args: argparse.Namespace) -> None:
    """The surrogate's incumbents as calib now reports them, from the stores of a bench
    that ran before: undeclared at a budget, the model's choice among the runs so far
    (``SurrogateOptimiser.best_guess`` told the store's first b runs, as the campaign
    with budget b was), verified on the same seeds. Declared incumbents stay."""
    from calib.optimisers import make_optimiser
    from calib.store import Store

    pr = PROBLEMS[p]
    state = args.out / f"state_{p}.json"
    recs = json.loads(state.read_text())
    for rec in recs:
        if rec["method"] != "surrogate":
            continue
        seed = rec["seed"]
        store = args.work / p / f"surrogate_{seed}" / "campaign.sqlite"
        if not store.is_file():
            print(f"{p} surrogate seed {seed}: no store at {store}; kept as it was", flush=True)
            continue
        runs = Store(store).records()
        doe = calib_doe(pr, "surrogate", seed, max(budgets), args.work, args.jobs)
        incs = []
        for row in rec["incumbents"]:
            b = row["budget"]
            if row["declared_at"] is not None:
                incs.append(row)
                continue
            o = doe.optimiser
            opt = make_optimiser(
                "surrogate",
                doe.parameters,
                doe.targets,
                doe.tolerance,
                o["replicates"],
                o["verify_replicates"],
                seed,
                None,
                o["max_verify_replicates"],
            )
            n = int(row.get("runs_started") or b)  # what the budget-b campaign had run
            for r in runs[:n]:
                vals = {
                    t.name: float(r.measures[t.measure])
                    for t in doe.targets
                    if r.ok and t.measure in r.measures
                }
                opt.tell(r.params, vals if len(vals) == len(doe.targets) else None)
            tr = Trace(incumbents={b: opt.best_guess() or {}}, started={b: n})
            new = incumbent_row(pr, "surrogate", seed, b, tr, args.jobs)
            new["note"] = "incumbent: best_guess (model's choice among the runs)"
            incs.append(new)
            print(
                f"{p} surrogate seed {seed} budget {b}: worst/tol {row['worst_over_tol']:.2f} -> "
                f"{new['worst_over_tol']:.2f}",
                flush=True,
            )
        rec["incumbents"] = incs
    state.write_text(json.dumps(recs, default=str))
    write_rows(args.out / f"incumbents_{p}.csv", [r for rec in recs for r in rec["incumbents"]])


def truth_floor(pr: Problem) -> dict[str, float]:
    """|verified mean - target| of the lab's own point on VERIFY_SEEDS, per goal."""
    point = {k: v for k, v in TRUTH.items() if k not in pr.fixed}
    ver = verify(pr, point, 1)
    return {g.measure: abs(ver.get(g.measure, math.nan) - LAB[g.measure][0]) for g in pr.goals}


def write_summary(out: Path, methods: list[str]) -> None:
    """summary.md and error_vs_budget.png over every problem benched in ``out``."""
    problems = [p for p in PROBLEMS if (out / f"state_{p}.json").is_file()]
    inc = [
        r
        for p in problems
        for rec in json.loads((out / f"state_{p}.json").read_text())
        for r in rec["incumbents"]
    ]
    # every method benched so far, not only this invocation's
    methods = [m for m in METHODS if any(r["method"] == m for r in inc)] + [
        m for m in methods if m not in METHODS
    ]
    metas = {
        p: json.loads((out / f"command_{p}.json").read_text())
        for p in problems
        if (out / f"command_{p}.json").is_file()
    }
    budgets = sorted({r["budget"] for r in inc})
    (out / "summary.md").write_text(summary(inc, problems, methods, budgets, metas))
    plot(inc, problems, methods, budgets, out / "error_vs_budget.png")


def main() -> None:
    global LAB
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", default="pile_mu_r,pile_two")
    ap.add_argument("--methods", default="surrogate,trial_and_error,acces,grainlearning,lhs")
    ap.add_argument("--seeds", type=int, default=5, help="optimiser seeds per method")
    ap.add_argument("--budgets", default="8,16,32")
    ap.add_argument("--jobs", type=int, default=2, help="LIGGGHTS processes at once")
    ap.add_argument("--out", type=Path, default=ROOT_DIR / "results" / "bench" / "calibration")
    ap.add_argument("--work", type=Path, default=Path("/tmp/calib-bench-calibration"))
    ap.add_argument(
        "--extend",
        action="store_true",
        help="re-run the finished method-seeds that lack one of --budgets (calib campaigns resume from --work)",
    )
    ap.add_argument("--summary-only", action="store_true", help="rewrite summary.md from the states")
    ap.add_argument(
        "--reguess",
        action="store_true",
        help="recompute the surrogate's undeclared incumbents from its stores (SurrogateOptimiser.best_guess)",
    )
    args = ap.parse_args()
    methods = args.methods.split(",")
    budgets = sorted(int(b) for b in args.budgets.split(","))
    args.out.mkdir(parents=True, exist_ok=True)
    os.environ[OUT_ENV] = str(args.out.resolve())
    LAB = lab_targets(_evals())
    print("lab:", LAB, flush=True)
    if args.reguess:
        for p in args.problems.split(","):
            reguess(p, budgets, args)
    elif not args.summary_only:
        for p in args.problems.split(","):
            bench_problem(p, methods, budgets, args)
    write_summary(args.out, methods)
    print((args.out / "summary.md").read_text())


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    main()
