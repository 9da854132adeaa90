#!/usr/bin/env python3
"""How calib's declaration rule behaves, on many seeds at no LIGGGHTS cost.

The benchmark's two pile problems (bench/calibration_efficiency.py) replayed on a stand-in:
each measure's mean response is a polynomial fitted to every pile run that benchmark made
on 2026-12-15 (the first 1224 lines of results/bench/calibration/cache.jsonl, so the
stand-in stays the same as the cache grows), plus Gaussian noise with the scatter those
runs show. The real SurrogateOptimiser then runs its ask/tell loop against it exactly as a
campaign would (Latin-hypercube start, one run at a time, verification seeds counted).

Because the stand-in's mean is known, every declaration can be checked against the truth:
it *holds* when the true mean at the declared point is inside every target's margin. So
this measures what the LIGGGHTS benchmark cannot afford to on 5 seeds: the rate of false
declarations and the runs to a declaration, per rule, over many seeds.

It is a model of the deck, not the deck: the LIGGGHTS benchmark stays the measurement
that counts. This study only chooses between rules.

Usage: python bench/declaration_study.py [--seeds 40] [--budget 32]
       [--rules seeds,model] [--out results/bench/declaration]
       python bench/declaration_study.py --judge results/bench/calibration
       python bench/declaration_study.py --scatter
(``--scatter``: the per-pour scatter of the cached runs, pooled over every point with 4 or
more seeds, and Bartlett's test of whether it is the same over the box.
``--judge``: the stand-in's mean at every point the LIGGGHTS benchmark's methods declared,
beside the benchmark's own 5-seed verification of it: a second opinion on which of those
declarations hold, since the verification of one point is itself a sample.)
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy.stats import qmc

ROOT_DIR = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT_DIR))

from calib.optimisers import SurrogateOptimiser, SurrogateSettings  # noqa: E402
from calib.space import Parameter, Target  # noqa: E402

CACHE = ROOT_DIR / "results/bench/calibration/cache.jsonl"
#: the benchmark's lab (results/bench/calibration/summary.md): mean, per-pour sd, margin
LAB = {"angle_deg": (22.01, 1.56, 1.0), "fill_bulk_density_kg_m3": (1268.0, 13.5, 15.0)}
PROBLEMS = {
    "pile_mu_r": {
        "params": {"mu_r": (0.02, 0.5)},
        "fixed": {"mu_s": 0.6},
        "measures": ["angle_deg"],
        "design": 3,
    },
    "pile_two": {
        "params": {"mu_s": (0.2, 1.0), "mu_r": (0.02, 0.5)},
        "fixed": {},
        "measures": ["angle_deg", "fill_bulk_density_kg_m3"],
        "design": 5,
    },
}


def _features(X: np.ndarray, degree: int) -> np.ndarray:
    """Polynomial features of (n, d) points up to ``degree`` (with cross terms)."""
    cols = [np.ones(len(X))]
    d = X.shape[1]

    def rec(start: int, deg: int, col: np.ndarray) -> None:
        for j in range(start, d):
            c = col * X[:, j]
            cols.append(c)
            if deg > 1:
                rec(j, deg - 1, c)

    rec(0, degree, np.ones(len(X)))
    return np.column_stack(cols)


class StandIn:
    """Mean response per measure (a least-squares polynomial over the cached runs) and
    the residual sd as the run-to-run noise."""

    def __init__(self, problem: str, degree: int = 3, lines: int | None = None):
        pr = PROBLEMS[problem]
        names = list(pr["params"])
        X, Y = [], {m: [] for m in pr["measures"]}
        # the cache only grows: its first ``lines`` lines are the same stand-in forever
        for line in CACHE.read_text().splitlines()[:lines]:
            r = json.loads(line)
            p, m = json.loads(r["key"])["p"], r["measures"]
            if any(abs(p.get(k, math.nan) - v) > 1e-9 for k, v in pr["fixed"].items()):
                continue
            if not all(k in p for k in names) or not all(math.isfinite(m.get(k, math.nan)) for k in Y):
                continue
            X.append([p[k] for k in names])
            for k in Y:
                Y[k].append(m[k])
        self.names, self.degree, X = names, degree, np.array(X)
        self.coef, self.noise = {}, {}
        F = _features(X, degree)
        for k, y in Y.items():
            c, *_ = np.linalg.lstsq(F, np.array(y), rcond=None)
            self.coef[k] = c
            self.noise[k] = float(np.std(np.array(y) - F @ c, ddof=F.shape[1]))
        self.n_runs = len(X)

    def mean(self, point: dict[str, float]) -> dict[str, float]:
        F = _features(np.array([[point[k] for k in self.names]]), self.degree)
        return {k: float((F @ c)[0]) for k, c in self.coef.items()}

    def sample(self, point: dict[str, float], rng: np.random.Generator) -> dict[str, float]:
        return {k: v + rng.normal(0, self.noise[k]) for k, v in self.mean(point).items()}


def one_seed(
    problem: str, truth: StandIn, rule: str, seed: int, budget: int, extra: dict | None = None
) -> dict:
    """One campaign of the real optimiser against the stand-in."""
    pr = PROBLEMS[problem]
    params = [Parameter(n, n, bounds=b) for n, b in pr["params"].items()]
    targets = [
        Target(f"{m}@pile", m, "pile", LAB[m][0], LAB[m][1], 8, tolerance=LAB[m][2]) for m in pr["measures"]
    ]
    opt = SurrogateOptimiser(
        params,
        targets,
        tolerance=2.0,
        replicates=1,
        verify=3,
        seed=seed,
        max_verify=12,
        settings=SurrogateSettings.from_mapping({"equivalence": rule, **(extra or {})}),
    )
    rng = np.random.default_rng(10_000 + seed)
    lo = np.array([b[0] for b in pr["params"].values()])
    hi = np.array([b[1] for b in pr["params"].values()])
    design = lo + qmc.LatinHypercube(d=len(params), seed=seed).random(pr["design"]) * (hi - lo)
    for row in design:
        p = dict(zip(pr["params"], map(float, row), strict=True))
        opt.tell(p, {f"{m}@pile": v for m, v in truth.sample(p, rng).items()})
    guesses = {}
    while opt.runs < budget and not opt.declared and opt.out_of_reach is None:
        asks = opt.ask(1)
        if not asks:
            break
        a = asks[0]
        for _ in range(min(a.replicates, budget - opt.runs)):
            opt.tell(a.point, {f"{m}@pile": v for m, v in truth.sample(a.point, rng).items()})
        if opt.runs in (8, 16) or (opt.runs > 8 and 8 not in guesses):
            guesses.setdefault(8 if opt.runs < 16 else 16, opt.best_guess())
    point = opt.declared.point if opt.declared else opt.best_guess()
    true = truth.mean(point) if point else {}
    miss = max(abs(true[m] - LAB[m][0]) / LAB[m][2] for m in pr["measures"]) if true else math.inf
    return {
        "problem": problem,
        "rule": rule,
        "seed": seed,
        "declared": opt.declared is not None,
        "runs": opt.declared.runs_used if opt.declared else opt.runs,
        "true_worst_over_margin": miss,
        "holds": miss < 1.0,
        "verifications": len(opt.verifications),
    }


def judge(folder: Path, cache_lines: int) -> str:
    """Markdown: per declared incumbent of the LIGGGHTS benchmark (its incumbents_*.csv at
    the largest budget), the bench's verified miss and the stand-in's, per target in
    units of its margin."""
    import csv

    lines = [
        "| problem | method | seed | declared at | target | bench's verified miss / margin | stand-in's miss / margin |",
        "|---|---|---|---|---|---|---|",
    ]
    for problem, pr in PROBLEMS.items():
        path = folder / f"incumbents_{problem}.csv"
        if not path.is_file():
            continue
        truth = StandIn(problem, lines=cache_lines)
        rows = list(csv.DictReader(path.open()))
        last = max(int(r["budget"]) for r in rows)
        for r in rows:
            if int(r["budget"]) != last or not r["declared_at"]:
                continue
            mean = truth.mean({k: float(r[f"param_{k}"]) for k in pr["params"]})
            for m in pr["measures"]:
                lab, _, margin = LAB[m]
                lines.append(
                    f"| {problem} | {r['method']} | {r['seed']} | {r['declared_at']} | {m} "
                    f"| {abs(float(r[f'verified_{m}']) - lab) / margin:.2f} | {abs(mean[m] - lab) / margin:.2f} |"
                )
    return "\n".join(lines) + "\n"


def scatter() -> str:
    """Per measure: the pooled per-pour sd over the cached points with >= 4 seeds, their
    count, and Bartlett's p for equal scatter at every point (the whole cache)."""
    from scipy.stats import bartlett

    groups: dict[tuple, dict[str, list[float]]] = {}
    for line in CACHE.read_text().splitlines():
        r = json.loads(line)
        p = json.loads(r["key"])["p"]
        g = groups.setdefault(tuple(sorted(p.items())), {})
        for m in LAB:
            v = r["measures"].get(m)
            if v is not None and math.isfinite(v):
                g.setdefault(m, []).append(float(v))
    out = []
    for m in LAB:
        vs = [np.array(g[m]) for g in groups.values() if len(g.get(m, [])) >= 4]
        dof = sum(len(v) - 1 for v in vs)
        pooled = math.sqrt(sum(float(((v - v.mean()) ** 2).sum()) for v in vs) / dof)
        out.append(
            f"{m}: pooled sd {pooled:.3g} over {len(vs)} points, Bartlett p {bartlett(*vs).pvalue:.2f}"
        )
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=40)
    ap.add_argument("--budget", type=int, default=32)
    ap.add_argument("--rules", default="seeds,model")
    ap.add_argument("--problems", default="pile_mu_r,pile_two")
    ap.add_argument(
        "--cache-lines", type=int, default=1224, help="fit the stand-in on the cache's first N lines"
    )
    ap.add_argument("--setting", action="append", default=[], help="KEY=NUMBER, a SurrogateSettings override")
    ap.add_argument("--out", type=Path, default=ROOT_DIR / "results/bench/declaration")
    ap.add_argument("--judge", type=Path, help="a calibration benchmark's folder: judge its declarations")
    ap.add_argument("--scatter", action="store_true", help="the cached runs' scatter and its uniformity")
    a = ap.parse_args(argv)
    if a.scatter:
        print(scatter())
        return 0
    if a.judge:
        text = judge(a.judge, a.cache_lines)
        (a.judge / "declarations_judged.md").write_text(
            "# The LIGGGHTS benchmark's declarations, judged by the stand-in\n\n"
            f"`python bench/declaration_study.py --judge {a.judge}`: the stand-in's mean (a cubic fitted to the "
            f"cache's first {a.cache_lines} lines) at each declared point, beside the bench's 5-seed "
            "verification. A miss below 1 holds.\n\n" + text
        )
        print(text)
        return 0
    extra = {k: float(v) for k, v in (kv.split("=", 1) for kv in a.setting)}
    a.out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    rows, lines = [], ["# Declaration rules on a stand-in of the pile deck", ""]
    for problem in a.problems.split(","):
        truth = StandIn(problem, lines=a.cache_lines)
        lines.append(
            f"- {problem}: stand-in fitted on {truth.n_runs} pile runs of the cache's first {a.cache_lines} lines; noise sd "
            + ", ".join(f"{k} {v:.3g}" for k, v in truth.noise.items())
        )
        for rule in a.rules.split(","):
            for s in range(a.seeds):
                rows.append(one_seed(problem, truth, rule, s, a.budget, extra))
                print(json.dumps(rows[-1]), flush=True)
    lines += [
        "",
        f"Command: `python bench/declaration_study.py --seeds {a.seeds} --budget {a.budget} --rules {a.rules} "
        f"--problems {a.problems} --cache-lines {a.cache_lines}"
        + "".join(f" --setting {kv}" for kv in a.setting)
        + f"`, {time.time() - t0:.0f} s. Holds: the stand-in's true mean at the "
        "declared point is inside every target's margin.",
        "",
        "| problem | rule | seeds | declared | held (of declared) | runs to declaration, median [quartiles] "
        "| runs to a declaration that holds, median over all seeds |",
        "|---|---|---|---|---|---|---|",
    ]
    for problem in a.problems.split(","):
        for rule in a.rules.split(","):
            rs = [r for r in rows if r["problem"] == problem and r["rule"] == rule]
            dec = [r for r in rs if r["declared"]]
            held = [r for r in dec if r["holds"]]
            q = np.percentile([r["runs"] for r in dec], [25, 50, 75]) if dec else [math.nan] * 3
            # a seed whose declaration does not hold, or never declares, has not got there
            # within the budget: it counts as budget + 1 in the median over all seeds
            reach = [r["runs"] if r["declared"] and r["holds"] else a.budget + 1 for r in rs]
            med = statistics.median(reach)
            lines.append(
                f"| {problem} | {rule} | {len(rs)} | {len(dec)} | {len(held)} | {q[1]:.0f} [{q[0]:.0f}, {q[2]:.0f}] "
                f"| {'> budget' if med > a.budget else f'{med:.0f}'} |"
            )
    (a.out / "rows.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    (a.out / "summary.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
