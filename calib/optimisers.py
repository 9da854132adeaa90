"""Optimisers behind one ask/tell interface (as Optuna's): ``ask(n)`` proposes up to n
points, ``tell(point, values)`` reports one simulation's measures at a point, and
``declared`` holds the calibrated point once the optimiser's stop rule is met.

One DEM run is a noisy sample, not a function value (docs/architecture.md: 1.5 deg seed-to-seed
on a small pile; 7 % on a draught from the MPI split alone). So:

* :class:`SurrogateOptimiser` fits a Gaussian process *with a fitted noise term* to
  every simulation (replicates are separate observations), picks the next point by
  the expected squared miss E[(f(x) - target)^2] = (mu - target)^2 + sigma_f^2, and
  declares only when the model's *mean* response (not a lucky run) sits inside the
  tolerance band with its own uncertainty included, then spends ``verify`` fresh
  seeds at that point before it trusts it;
  It stops early, with ``out_of_reach`` set, when even the model's optimistic edge
  over the whole box misses a target: the bounds or the model's physics are wrong,
  and more runs would only spend the budget;
* :class:`TrialAndError` is the papers' manual practice: move one parameter at a
  time, keep a move if the single run got closer, stop at the first run inside the
  band. It is here to be compared with, and it chases noise as the papers did.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import stats
from scipy.linalg import cho_factor, cho_solve
from scipy.optimize import minimize
from scipy.stats import qmc

from calib.objectives import objective, tolerance_band
from calib.settings import from_mapping
from calib.space import Parameter, Target, point_key

Point = dict[str, Any]


@dataclass(frozen=True)
class SurrogateSettings:
    """The surrogate's tuning constants; a doe.yaml overrides them under
    ``optimiser: {settings: {...}}``. Distances are in the unit cube of the parameters.

    Gaussian process: ``length_scale_bounds``, ``signal_variance_bounds`` and
    ``noise_variance_bounds`` (variances in units of the residual's SD squared) bound
    the hyperparameters; ``start_length_scale`` / ``start_noise_variance`` start the
    first of ``1 + restarts`` likelihood maximisations.

    Search: ``candidates`` Sobol points plus ``local_candidates`` jittered copies of
    done points (``local_jitter``); ``min_observations`` successful runs before a model
    is fitted; ``batch_min_spacing`` between the points of one batch.

    Stop rules: the model declares when its mean plus two of its sd lies within
    ``declare_band_fraction`` of the tolerance band; a target is out of reach after at
    least max(``reach_min_runs``, ``reach_runs_per_parameter`` x parameters) runs; a point
    whose verification failed keeps ``failed_exclusion_radius`` of space closed."""

    length_scale_bounds: tuple[float, float] = (0.08, 4.0)
    signal_variance_bounds: tuple[float, float] = (1e-3, 10.0)
    noise_variance_bounds: tuple[float, float] = (1e-4, 4.0)
    start_length_scale: float = 0.5
    start_noise_variance: float = 0.3
    restarts: int = 4
    candidates: int = 2048
    local_candidates: int = 256
    local_jitter: float = 0.05
    min_observations: int = 3
    batch_min_spacing: float = 0.08
    declare_band_fraction: float = 0.6
    reach_min_runs: int = 8
    reach_runs_per_parameter: int = 4
    failed_exclusion_radius: float = 0.05

    @classmethod
    def from_mapping(cls, values: dict[str, Any] | None) -> SurrogateSettings:
        """Defaults with ``values`` on top (:func:`calib.settings.from_mapping`)."""
        return from_mapping(cls, values)


@dataclass
class Ask:
    """A point to simulate and how many replicate seeds (``replicates``) it needs;
    ``phase`` is 'search' or 'verify'."""

    point: Point
    replicates: int = 1
    phase: str = "search"


@dataclass
class Declaration:
    point: Point
    predicted: dict[str, tuple[float, float]]  # target -> (mean, sd of the mean), model units
    runs_used: int
    note: str = ""
    uncertainty: dict[str, tuple[float, float]] = field(default_factory=dict)  # param -> interval


# ----------------------------------------------------------------------- the GP


class GaussianProcess:
    """GP regression on the unit cube: linear mean + squared-exponential kernel with
    per-dimension length scales + white noise, hyperparameters by maximum marginal
    likelihood. X: (n, d) in [0, 1]; y: (n,)."""

    def __init__(
        self, X: np.ndarray, y: np.ndarray, seed: int = 0, settings: SurrogateSettings | None = None
    ):
        self.settings = settings or SurrogateSettings()
        self.X = np.asarray(X, float)
        self.y = np.asarray(y, float)
        n, d = self.X.shape
        A = np.c_[np.ones(n), self.X]
        # linear trend first: a calibration response is mostly monotone in each parameter
        self.beta = (
            np.linalg.lstsq(A, self.y, rcond=None)[0] if n > d + 1 else np.r_[self.y.mean(), np.zeros(d)]
        )
        r = self.y - A @ self.beta
        self.scale = float(r.std()) or float(self.y.std()) or 1.0
        self.r = r / self.scale
        self._fit(seed)

    def _K(self, A: np.ndarray, B: np.ndarray, ell: np.ndarray, sf2: float) -> np.ndarray:
        D = ((A[:, None, :] - B[None, :, :]) / ell) ** 2
        return sf2 * np.exp(-0.5 * D.sum(-1))

    def _nll(self, theta: np.ndarray) -> float:
        d = self.X.shape[1]
        ell, sf2, sn2 = np.exp(theta[:d]), np.exp(theta[d]), np.exp(theta[d + 1])
        K = self._K(self.X, self.X, ell, sf2) + (sn2 + 1e-8) * np.eye(len(self.X))
        try:
            c = cho_factor(K, lower=True)
        except np.linalg.LinAlgError:
            return 1e10
        a = cho_solve(c, self.r)
        return float(0.5 * self.r @ a + np.log(np.diag(c[0])).sum())

    def _fit(self, seed: int) -> None:
        d = self.X.shape[1]
        rng = np.random.default_rng(seed)
        s = self.settings
        bounds = [tuple(map(math.log, s.length_scale_bounds))] * d + [
            tuple(map(math.log, s.signal_variance_bounds)),
            tuple(map(math.log, s.noise_variance_bounds)),
        ]
        best = None
        starts = [np.r_[np.full(d, math.log(s.start_length_scale)), 0.0, math.log(s.start_noise_variance)]]
        starts += [np.array([rng.uniform(lo, hi) for lo, hi in bounds]) for _ in range(s.restarts)]
        for s in starts:
            res = minimize(self._nll, s, method="L-BFGS-B", bounds=bounds)
            if best is None or res.fun < best.fun:
                best = res
        th = best.x
        self.ell, self.sf2, self.sn2 = np.exp(th[:d]), float(np.exp(th[d])), float(np.exp(th[d + 1]))
        K = self._K(self.X, self.X, self.ell, self.sf2) + (self.sn2 + 1e-8) * np.eye(len(self.X))
        self._c = cho_factor(K, lower=True)
        self._a = cho_solve(self._c, self.r)

    @property
    def noise_sd(self) -> float:
        """Estimated run-to-run noise (sd of one simulation), in y units."""
        return math.sqrt(self.sn2) * self.scale

    def predict(self, Xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Posterior mean and sd of the *noise-free* response at Xs (m, d)."""
        Xs = np.atleast_2d(Xs)
        Ks = self._K(Xs, self.X, self.ell, self.sf2)
        mu = Ks @ self._a
        v = cho_solve(self._c, Ks.T)
        var = np.maximum(self.sf2 - np.einsum("ij,ji->i", Ks, v), 1e-12)
        trend = np.c_[np.ones(len(Xs)), Xs] @ self.beta
        return trend + mu * self.scale, np.sqrt(var) * self.scale


# ------------------------------------------------------------------ optimisers


class _Base:
    def __init__(
        self,
        params: list[Parameter],
        targets: list[Target],
        tolerance: float = 2.0,
        replicates: int = 1,
        verify: int = 3,
        seed: int = 0,
        max_verify: int = 0,
    ):
        self.params, self.targets = params, targets
        self.k = tolerance
        self.replicates, self.verify = replicates, verify
        # an equivalence test needs a scatter, so at least two seeds when it verifies at all
        self.max_verify = max(max_verify or 4 * verify, verify, 2 if verify else 0)
        self.seed = seed
        self.obs: list[tuple[Point, dict[str, float] | None]] = []
        self.declared: Declaration | None = None

    def u(self, point: Point) -> np.ndarray:
        return np.array([p.to_unit(point[p.name]) for p in self.params])

    def point(self, u: np.ndarray) -> Point:
        return {p.name: p.from_unit(x) for p, x in zip(self.params, u, strict=True)}

    def tell(self, point: Point, values: dict[str, float] | None) -> None:
        """One simulation's target values at ``point`` (None: the run failed)."""
        self.obs.append((dict(point), values))

    def best_guess(self) -> Point | None:
        """The point this optimiser would report undeclared; None: no model-based choice
        (the campaign then takes the run point with the best replicate-mean objective)."""
        return None

    @property
    def runs(self) -> int:
        return len(self.obs)


class SurrogateOptimiser(_Base):
    """GP surrogate per target; next point by expected squared miss; noise-aware stop."""

    def __init__(self, *a, settings: SurrogateSettings | None = None, **kw):
        super().__init__(*a, **kw)
        self.settings = settings or SurrogateSettings()
        self._verifying: Point | None = None
        self._verify_start = 0
        self._verify_target = 0  # seeds the current verification has asked for
        self.verifications: list[dict[str, Any]] = []  # every equivalence test, for the record
        self.gps: dict[str, GaussianProcess] = {}
        self._bad: list[np.ndarray] = []  # points whose verification runs all failed
        self._tested: list[np.ndarray] = []  # points whose equivalence test failed
        self._cooldown = False
        self.history: list[dict[str, Any]] = []
        self.out_of_reach: dict[str, Any] | None = None

    def _fit(self) -> bool:
        good = [(self.u(p), v) for p, v in self.obs if v is not None]
        if len(good) < self.settings.min_observations:
            return False
        X = np.array([g[0] for g in good])
        self.gps = {}
        for t in self.targets:
            ys = np.array([g[1].get(t.name, np.nan) for g in good], float)
            m = np.isfinite(ys)
            if m.sum() < self.settings.min_observations:
                return False
            self.gps[t.name] = GaussianProcess(X[m], ys[m], seed=self.seed, settings=self.settings)
        return True

    def _expected_loss(self, U: np.ndarray) -> np.ndarray:
        loss = np.zeros(len(U))
        for t in self.targets:
            mu, sd = self.gps[t.name].predict(U)
            loss += t.weight * ((mu - t.mean) ** 2 + sd**2) / t.sd**2
        return loss

    def _candidates(self) -> np.ndarray:
        d = len(self.params)
        s = self.settings
        sob = qmc.Sobol(d=d, scramble=True, seed=self.seed + self.runs).random(s.candidates)
        done = np.array([self.u(p) for p, _ in self.obs]) if self.obs else np.zeros((0, d))
        rng = np.random.default_rng(self.seed + 7 * self.runs)
        n = s.local_candidates
        local = (
            (done[rng.integers(0, len(done), n)] + rng.normal(0, s.local_jitter, (n, d)))
            if len(done)
            else np.zeros((0, d))
        )
        return np.clip(np.vstack([sob, local, done]), 0, 1)

    def _reach(self, U: np.ndarray) -> dict[str, Any] | None:
        """A target no candidate reaches even at the model's optimistic edge (the mean
        response +- 2 sd over the whole box), once there are enough runs to say so:
        the bounds (or the model's physics) cannot meet it, so more runs are wasted."""
        s = self.settings
        if self.runs < max(s.reach_min_runs, s.reach_runs_per_parameter * len(self.params)):
            return None
        for t in self.targets:
            mu, sd = self.gps[t.name].predict(U)
            lo, hi = float((mu - 2 * sd).min()), float((mu + 2 * sd).max())
            band = self._band(t, max(self.verify, 1))
            if t.mean + band < lo or t.mean - band > hi:
                return {
                    "target": t.name,
                    "mean": t.mean,
                    "band": band,
                    "model_range": [float(mu.min()), float(mu.max())],
                    "optimistic_range": [lo, hi],
                    "runs": self.runs,
                }
        return None

    def _band(self, t: Target, n: int) -> float:
        return tolerance_band(t, self.k, self.gps[t.name].noise_sd, n)

    def best_guess(self) -> Point | None:
        """The run point the model believes best when nothing is declared: the lowest
        expected squared miss under the GP (its noise-free prediction), so that one lucky
        run of a noisy model does not win. None while too few runs fit a model."""
        if not self._fit():
            return None
        pts: dict[str, Point] = {}
        for p, v in self.obs:
            if v is not None:
                pts.setdefault(point_key(p), dict(p))
        cand = list(pts.values())
        loss = self._expected_loss(np.array([self.u(p) for p in cand]))
        return cand[int(np.argmin(loss))]

    def _check_declare(self, U: np.ndarray, loss: np.ndarray) -> None:
        i = int(np.argmin(loss))
        best = U[i]
        pred, inside = {}, True
        for t in self.targets:
            mu, sd = self.gps[t.name].predict(best[None])
            pred[t.name] = (float(mu[0]), float(sd[0]))
            # the model's mean, plus two of its own sd, must sit well inside the band
            if abs(mu[0] - t.mean) + 2 * sd[0] > self.settings.declare_band_fraction * self._band(
                t, max(self.verify, 1)
            ):
                inside = False
        self.history.append(
            {"runs": self.runs, "best": self.point(best), "predicted": pred, "expected_loss": float(loss[i])}
        )
        near_bad = any(
            np.linalg.norm(best - b) < self.settings.failed_exclusion_radius for b in self._bad
        ) or any(np.linalg.norm(best - b) < 1e-3 for b in self._tested)
        if inside and self._verifying is None and not self._cooldown and not near_bad:
            if self.verify > 0:
                self._verifying, self._verify_start = self.point(best), self.runs
                self._verify_target = self.verify
            else:
                self.declared = Declaration(
                    self.point(best), pred, self.runs, "model inside band", self._intervals(U, best)
                )

    def _intervals(self, U: np.ndarray, best: np.ndarray) -> dict[str, tuple[float, float]]:
        """Per parameter: the range of candidates whose predicted miss is inside the
        band for every target (a plausible-set width, the calibration's uncertainty)."""
        ok = np.ones(len(U), bool)
        for t in self.targets:
            mu, _ = self.gps[t.name].predict(U)
            ok &= np.abs(mu - t.mean) <= self._band(t, max(self.verify, 1))
        out = {}
        for j, p in enumerate(self.params):
            vals = U[ok, j] if ok.any() else best[j : j + 1]
            lo, hi = p.from_unit(vals.min()), p.from_unit(vals.max())
            out[p.name] = (lo, hi) if not p.discrete else (str(lo), str(hi))
        return out

    def _equivalence(self) -> str:
        """The verification as an equivalence test (two one-sided tests at 5 %): the
        90 % confidence interval of (simulated mean - target), from the verification
        seeds' own scatter with Student's t, must lie inside +-margin for every target
        (:meth:`Target.margin`). Returns 'equivalent', 'different' (the mean itself is
        outside the margin) or 'undecided' (more seeds could settle it). A noisier model
        thus needs more seeds, never fewer; each test is kept in ``verifications``."""
        vals = [v for p, v in self.obs[self._verify_start :] if v is not None]
        record: dict[str, Any] = {"point": dict(self._verifying or {}), "seeds": len(vals), "targets": {}}
        verdict = "equivalent" if vals else "different"
        for t in self.targets:
            ys = np.array([v[t.name] for v in vals if t.name in v], float)
            ys = ys[np.isfinite(ys)]  # a run without a value is no evidence either way
            delta = t.margin(self.k)
            if len(ys) < 2:
                record["targets"][t.name] = {"n": len(ys), "margin": delta}
                verdict = "different" if not len(ys) else ("undecided" if verdict != "different" else verdict)
                continue
            diff, sd, n = float(ys.mean() - t.mean), float(ys.std(ddof=1)), len(ys)
            half = float(stats.t.ppf(0.95, n - 1)) * sd / math.sqrt(n)
            need = math.ceil((half * math.sqrt(n) / (delta - abs(diff))) ** 2) if abs(diff) < delta else None
            record["targets"][t.name] = {
                "n": n,
                "mean_minus_target": diff,
                "ci90": [diff - half, diff + half],
                "margin": delta,
                "sd": sd,
                "seeds_needed": need,
            }
            if abs(diff) >= delta:
                verdict = "different"
            elif abs(diff) + half >= delta and verdict == "equivalent":
                verdict = "undecided"
        record["verdict"] = verdict
        self.verifications.append(record)
        return verdict

    def ask(self, n: int = 1) -> list[Ask]:
        if self.declared:
            return []
        if self._verifying is not None:
            done = self.runs - self._verify_start
            if done < self._verify_target:
                return [Ask(self._verifying, self._verify_target - done, "verify")]
            verdict = self._equivalence()
            if verdict == "undecided" and self._verify_target < self.max_verify:
                # the interval straddles the margin: more seeds, up to max_verify
                self._verify_target = min(self.max_verify, 2 * self._verify_target)
                return [Ask(self._verifying, self._verify_target - done, "verify")]
            if verdict == "equivalent" and self._fit():
                U = self._candidates()
                best = self.u(self._verifying)
                pred = {
                    t.name: tuple(float(x[0]) for x in self.gps[t.name].predict(best[None]))
                    for t in self.targets
                }
                n = self.verifications[-1]["seeds"]
                self.declared = Declaration(
                    self._verifying,
                    pred,
                    self.runs,
                    f"equivalent to the targets on {n} fresh seeds (90 % CI within the margin)",
                    self._intervals(U, best),
                )
                return []
            # failed verification: its runs stay as data; search at least one batch before
            # verifying again. This very point is never tested again (a fresh test of it
            # would be another 5 % chance to pass by luck), and a point whose verification
            # runs all failed keeps its neighbourhood closed too
            self._tested.append(self.u(self._verifying))
            if not any(v is not None for _, v in self.obs[self._verify_start :]):
                self._bad.append(self.u(self._verifying))
            self._verifying = None
            self._cooldown = True
        if not self._fit():
            rng = np.random.default_rng(self.seed + self.runs)
            return [Ask(self.point(rng.random(len(self.params))), self.replicates) for _ in range(n)]
        U = self._candidates()
        loss = self._expected_loss(U)
        self.out_of_reach = self._reach(U)
        if self.out_of_reach is not None:
            return []
        self._check_declare(U, loss)
        if self._verifying is not None:
            return [Ask(self._verifying, self.verify, "verify")]
        if self.declared:
            return []
        self._cooldown = False
        asks, chosen = [], list(self._bad)
        order = np.argsort(loss)
        for i in order:
            # a batch spreads out: no two asks closer than batch_min_spacing in the unit cube
            if all(np.linalg.norm(U[i] - c) > self.settings.batch_min_spacing for c in chosen):
                chosen.append(U[i])
                asks.append(Ask(self.point(U[i]), self.replicates))
            if len(asks) == n:
                break
        return asks


class TrialAndError(_Base):
    """One factor at a time from ``start``, the way kure2021 and ucgul2020 calibrated:
    each step judged by a single run; stop at the first run inside the band."""

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self.current: Point = {
            p.name: (p.start if p.start is not None else p.from_unit(0.5)) for p in self.params
        }
        self.current_loss = math.inf
        self.steps = {p.name: (p.step if p.step else None) for p in self.params}
        self.unit_step = {p.name: 0.25 for p in self.params}
        self.i = 0
        self.direction = 1
        self.tried_both = False
        self._pending: Point | None = None
        self.stalled = False

    def _move(self, point: Point, p: Parameter, direction: int) -> Point:
        if p.discrete:
            idx = p.levels.index(point[p.name]) if point[p.name] in p.levels else 0
            j = int(np.clip(idx + direction, 0, len(p.levels) - 1))
            return {**point, p.name: p.levels[j]}
        if self.steps[p.name]:
            lo, hi = p.bounds
            return {**point, p.name: float(np.clip(point[p.name] + direction * self.steps[p.name], lo, hi))}
        u = p.to_unit(point[p.name]) + direction * self.unit_step[p.name]
        return {**point, p.name: p.from_unit(u)}

    def ask(self, n: int = 1) -> list[Ask]:
        if self.declared or self.stalled:
            return []
        if not self.obs:
            self._pending = dict(self.current)
        else:
            p = self.params[self.i % len(self.params)]
            self._pending = self._move(self.current, p, self.direction)
        return [Ask(self._pending, 1)]

    def tell(self, point: Point, values: dict[str, float] | None) -> None:
        super().tell(point, values)
        loss = objective(values or {}, self.targets)
        inside = values is not None and all(
            t.name in values and abs(values[t.name] - t.mean) <= tolerance_band(t, self.k, 0.0, 1)
            for t in self.targets
        )
        if loss < self.current_loss:
            self.current, self.current_loss = dict(point), loss
            self.tried_both = False
        elif self.obs and len(self.obs) > 1:
            if not self.tried_both:
                self.direction, self.tried_both = -self.direction, True
            else:
                p = self.params[self.i % len(self.params)]
                self.unit_step[p.name] /= 2
                if self.steps[p.name]:
                    self.steps[p.name] /= 2
                self.i += 1
                self.direction, self.tried_both = 1, False
                if all(s < 0.01 for s in self.unit_step.values()):
                    self.stalled = True
        if inside:
            self.declared = Declaration(
                dict(point),
                {t.name: (values[t.name], math.nan) for t in self.targets},
                self.runs,
                "first single run inside the band",
            )


def out_of_reach_text(reach: dict[str, Any]) -> str:
    """Why the search stopped before its budget, and what to do about it."""
    lo, hi = reach["model_range"]
    return (
        f"target {reach['target']} = {reach['mean']:.4g} +- {reach['band']:.3g} is out of reach: after "
        f"{reach['runs']} runs the model's response spans {lo:.4g} to {hi:.4g} over the whole parameter box "
        "(its optimistic edge misses too). Widen the bounds, search another parameter, or run "
        "`calib diagnose` to find the physics the model lacks."
    )


class NoOptimiser(_Base):
    """Design only: nothing to ask."""

    def ask(self, n: int = 1) -> list[Ask]:
        return []


def make_optimiser(
    kind: str,
    params: list[Parameter],
    targets: list[Target],
    tolerance: float,
    replicates: int,
    verify: int,
    seed: int,
    settings: dict[str, Any] | None = None,
    max_verify: int = 0,
) -> _Base:
    """The optimiser of a doe's ``optimiser.kind``; ``settings`` (the surrogate's only)
    override :class:`SurrogateSettings`."""
    cls = {"surrogate": SurrogateOptimiser, "trial_and_error": TrialAndError, "none": NoOptimiser}[kind]
    kw: dict[str, Any] = {}
    if kind == "surrogate":
        kw["settings"] = SurrogateSettings.from_mapping(settings)
    return cls(
        params,
        targets,
        tolerance=tolerance,
        replicates=replicates,
        verify=verify,
        seed=seed,
        max_verify=max_verify,
        **kw,
    )
