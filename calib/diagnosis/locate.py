"""Locate: residuals of the recorded features against the simulated ones, their
scatter, and where they are significant.

Scatter. A feature's standard error combines both sides' replicate scatter, each at
least the pooled scatter of its kind (two seeds underestimate it). With few replicates
the standard error itself is uncertain, so it is widened by the Student-t factor of its
Welch-Satterthwaite degrees of freedom (t_{0.975,nu} / z_{0.975}): a residual then
counts as much as its t-statistic does.

Correlation. Features of one pass are correlated (a denser bed raises entry, steady and
exit alike). Their correlation is estimated from the simulated replicates, pooled over
conditions and shrunk toward independence; chi-square and every fit use it, and the
BIC counts the effective number of features.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import stats

from calib.diagnosis.features import FORCE, FeatureTable, Key, kind, phases
from calib.diagnosis.settings import DiagnosisSettings
from calib.stats import wls_known_scatter

LARGE_DOF = 1e6  # a pooled scatter is known well: its t-factor is the normal one


@dataclass
class Floor:
    """Pooled scatter per feature kind: ``sd`` (units of the kind), ``cv`` (-), and
    the degrees of freedom behind them."""

    sd: dict[str, float] = field(default_factory=dict)
    cv: dict[str, float] = field(default_factory=dict)
    dof: dict[str, int] = field(default_factory=dict)

    def at(self, key: Key, size: float) -> float:
        """The scatter of one value of ``key`` at ``size``: the pooled CV times the size
        (DEM scatter grows with the force), at least half the pooled SD."""
        k = kind(key[1], key[2])
        if key[2] == "approach":
            return self.sd.get(k, 0.0)  # the true force is zero there: no size to scale with
        return max(self.cv.get(k, 0.0) * abs(size), 0.5 * self.sd.get(k, 0.0))


def pooled_scatter(*tables: FeatureTable) -> Floor:
    """Pooled replicate SD and CV per feature kind over every table and condition. DEM
    scatter grows with the force (a deeper tool scatters more), hence the CV; it is
    the ratio of the pooled variance to the pooled squared mean, so that features with
    a mean near zero (a vertical force) do not blow it up."""
    num: dict[str, float] = {}
    msq: dict[str, float] = {}
    den: dict[str, int] = {}
    for t in tables:
        for key, vals in t.values.items():
            v = np.asarray([x for x in vals.values() if math.isfinite(x)], float)
            if len(v) < 2:
                continue
            k = kind(key[1], key[2])
            num[k] = num.get(k, 0.0) + np.var(v, ddof=1) * (len(v) - 1)
            msq[k] = msq.get(k, 0.0) + float(v.mean()) ** 2 * (len(v) - 1)
            den[k] = den.get(k, 0) + len(v) - 1
    fl = Floor()
    for k, d in den.items():
        fl.sd[k] = math.sqrt(num[k] / d)
        fl.cv[k] = math.sqrt(num[k] / msq[k]) if msq[k] > 0 else 0.0
        fl.dof[k] = d
    return fl


@dataclass
class Floors:
    """The recordings' and the simulations' pooled scatter, kept apart: a load cell's
    noise is not a bed's."""

    rec: Floor
    sim: Floor

    @classmethod
    def of(cls, rec: FeatureTable, sim: FeatureTable) -> Floors:
        return cls(pooled_scatter(rec), pooled_scatter(sim))

    def recorded(self, key: Key, size: float) -> float:
        """A recorded value's scatter (the simulations' where the lab gave no repeats)."""
        k = kind(key[1], key[2])
        return (self.rec if self.rec.dof.get(k) else self.sim).at(key, size)


def feature_correlation(sim: FeatureTable, shrinkage: float) -> dict[tuple, float]:
    """Correlation between feature types (observable, phase), from the simulated
    replicates' deviations about their condition means, pooled over conditions and
    shrunk: R = (1 - s) R_hat + s I. Returns {(type_a, type_b): r} for a != b."""
    by_cond: dict[str, dict[tuple[str, str], dict[str, float]]] = {}
    for (c, o, p), vals in sim.values.items():
        by_cond.setdefault(c, {})[(o, p)] = vals
    sums: dict[tuple, list[float]] = {}
    for feats in by_cond.values():
        types = sorted(feats)
        for i, a in enumerate(types):
            for b in types[i + 1 :]:
                reps = sorted(set(feats[a]) & set(feats[b]))
                if len(reps) < 2:
                    continue
                xa = np.array([feats[a][r] for r in reps])
                xb = np.array([feats[b][r] for r in reps])
                da, db = xa - xa.mean(), xb - xb.mean()
                s = sums.setdefault((a, b), [0.0, 0.0, 0.0])
                s[0] += float(da @ db)
                s[1] += float(da @ da)
                s[2] += float(db @ db)
    out = {}
    for (a, b), (sab, saa, sbb) in sums.items():
        if saa > 0 and sbb > 0:
            r = (1 - shrinkage) * sab / math.sqrt(saa * sbb)
            out[(a, b)] = out[(b, a)] = r
    return out


@dataclass(frozen=True)
class RemainderTest:
    """:meth:`Residuals.remainder_test`: ``t`` the sum of z^2, ``scale`` and ``dof`` of the
    scaled chi-square it is held against, ``p`` its upper tail."""

    t: float
    scale: float
    dof: float
    p: float


@dataclass
class Residuals:
    """Recorded minus simulated feature means, with their (t-widened) standard errors
    and the correlation of features within a condition."""

    keys: list[Key]
    r: np.ndarray  # recorded - simulated mean (units of each feature)
    se: np.ndarray  # combined standard error, t-widened
    sim: np.ndarray
    rec: np.ndarray
    corr: dict[tuple, float] = field(default_factory=dict)
    corr_raw: dict[tuple, float] = field(default_factory=dict)  # unshrunk: the tests' moments
    se_plain: np.ndarray | None = None  # the standard error before its t-widening

    @property
    def z(self) -> np.ndarray:
        return self.r / self.se

    def subset(self, keep: list[int]) -> Residuals:
        return Residuals(
            [self.keys[i] for i in keep],
            self.r[keep],
            self.se[keep],
            self.sim[keep],
            self.rec[keep],
            self.corr,
            self.corr_raw,
            None if self.se_plain is None else self.se_plain[keep],
        )

    def blocks(self, raw: bool = False) -> list[tuple[np.ndarray, np.ndarray]]:
        """Per condition: (indices, correlation matrix): the shrunk one, with its spectrum
        clipped so the likelihood can invert it, or with ``raw`` the estimate as it is
        (for moments only: never inverted)."""
        out = []
        conds = sorted({k[0] for k in self.keys})
        corr = self.corr_raw if raw else self.corr
        for c in conds:
            idx = np.array([i for i, k in enumerate(self.keys) if k[0] == c])
            types = [(self.keys[i][1], self.keys[i][2]) for i in idx]
            R = np.eye(len(idx))
            for a in range(len(idx)):
                for b in range(len(idx)):
                    if a != b:
                        R[a, b] = corr.get((types[a], types[b]), 0.0)
            if raw:
                out.append((idx, R))
                continue
            # a shrunk estimate can still be indefinite with many types: clip its spectrum
            w, v = np.linalg.eigh(R)
            R = (v * np.clip(w, 0.05, None)) @ v.T
            d = np.sqrt(np.diag(R))
            out.append((idx, R / np.outer(d, d)))
        return out

    def remainder_test(
        self, pred: np.ndarray | None = None, extra_var: np.ndarray | None = None, k: int = 0
    ) -> RemainderTest:
        """Whether what is left after ``pred`` (and its ``extra_var``) is more than the
        scatter: T = sum of z^2 against a scaled chi-square c chi2(nu) whose first two
        moments match T's under the features' correlation (Satterthwaite), nu less the
        ``k`` fitted parameters. The correlation enters only through tr C and tr C^2 of
        its unshrunk estimate, never inverted: from two or three seeds an inverted
        correlation magnifies its noise, and a Mahalanobis sum on n_eff degrees of freedom
        called a model with nothing missing mismatched 22-90 % of the time (synthetic
        residuals; 0-5 % with this test, by tests/test_diagnosis_unit.py)."""
        d = self.r - (pred if pred is not None else 0.0)
        var = self.se**2 + (extra_var if extra_var is not None else 0.0)
        t, tr, tr2 = float(np.sum(d * d / var)), 0.0, 0.0
        for idx, R in self.blocks(raw=True):
            sd = np.sqrt(var[idx])
            S = (self.se[idx][:, None] * R * self.se[idx][None, :]) + np.diag(var[idx] - self.se[idx] ** 2)
            C = S / np.outer(sd, sd)
            tr, tr2 = tr + float(np.trace(C)), tr2 + float(np.sum(C * C))
        if tr2 <= 0:
            return RemainderTest(t, 1.0, 0.0, 1.0)
        scale, nu = tr2 / tr, tr * tr / tr2
        return RemainderTest(t, scale, nu, float(stats.chi2.sf(t / scale, max(nu - k, 1.0))))

    def deviance(self, pred: np.ndarray | None = None, extra_var: np.ndarray | None = None) -> float:
        """-2 log likelihood of the residuals under ``pred`` (relative to the baseline's
        covariance): (r - pred)' S^-1 (r - pred) + ln det S - ln det S0, with S = D R D
        + diag(extra_var) per condition. With R = I and no extra variance this is the
        chi-square sum of z^2."""
        d = self.r - (pred if pred is not None else 0.0)
        total = 0.0
        for idx, R in self.blocks():
            D = np.diag(self.se[idx])
            S0 = D @ R @ D
            S = S0 + (np.diag(extra_var[idx]) if extra_var is not None else 0.0)
            total += float(d[idx] @ np.linalg.solve(S, d[idx]))
            if extra_var is not None:
                total += float(np.linalg.slogdet(S)[1] - np.linalg.slogdet(S0)[1])
        return total

    def n_eff(self) -> float:
        """Effective number of independent features: per condition (tr R)^2 / tr R^2."""
        return float(sum(np.trace(R) ** 2 / np.trace(R @ R) for _, R in self.blocks())) if self.keys else 0.0


def residuals(rec: FeatureTable, sim: FeatureTable, floors: Floors, settings: DiagnosisSettings) -> Residuals:
    """Residuals of every feature present in both tables (see the module docstring).

    Each side's scatter is its pooled scatter at the feature's size (many degrees of
    freedom), not the SD of its own two or three values; a lab's own sd (a scalar
    table) is used as given, with n - 1 degrees of freedom. Approach features have an
    exactly zero simulated side."""
    keys, r, se, sv, rv, plain = [], [], [], [], [], []
    t975 = stats.norm.ppf(0.975)
    floor_rec, floor_sim = floors.rec, floors.sim
    for key in sorted(rec.keys() & sim.keys()):
        mr, sr, nr = rec.stats(key)
        ms, _, ns = sim.stats(key)
        if not (math.isfinite(mr) and math.isfinite(ms)) or nr < 1 or ns < 1:
            continue
        k = kind(key[1], key[2])
        size = max(abs(mr), abs(ms))
        if key[2] == "approach":
            sd_r, dof_r = floor_rec.at(key, size), floor_rec.dof.get(k, 0)
            if not dof_r:
                sd_r, dof_r = rec.own_se.get(key, 0.0) * math.sqrt(nr), settings.approach_batches - 1
            sd_s, dof_s = 0.0, LARGE_DOF
        else:
            if key in rec.summary and math.isfinite(sr) and nr > 1:
                sd_r, dof_r = sr, nr - 1
            else:
                fr = floor_rec if floor_rec.dof.get(k) else floor_sim
                sd_r, dof_r = fr.at(key, size), fr.dof.get(k, LARGE_DOF)
            fs = floor_sim if floor_sim.dof.get(k) else floor_rec
            sd_s, dof_s = fs.at(key, size), fs.dof.get(k, LARGE_DOF)
        a, b = sd_r**2 / nr, sd_s**2 / ns
        if a + b <= 0:
            continue  # no scatter on either side: no test is possible
        nu = (a + b) ** 2 / ((a**2 / max(dof_r, 1)) + (b**2 / max(dof_s, 1)))
        widen = stats.t.ppf(0.975, max(nu, 1.0)) / t975
        keys.append(key)
        r.append(mr - ms)
        se.append(math.sqrt(a + b) * widen)
        plain.append(math.sqrt(a + b))
        sv.append(ms)
        rv.append(mr)
    return Residuals(keys, np.array(r), np.array(se), np.array(sv), np.array(rv), se_plain=np.array(plain))


def locate(
    res: Residuals,
    windows: dict[str, tuple[float, float]],
    xmax: dict[str, float],
    condition_values: dict[str, dict[str, float]],
    settings: DiagnosisSettings,
) -> tuple[list[dict], list[dict]]:
    """Significant feature residuals (Bonferroni over features) and trends of the
    steady residual with the condition variables (weighted regression, known scatter)."""
    where = []
    m = max(len(res.keys), 1)
    for (cond, obs, ph), r, z in zip(res.keys, res.r, res.z, strict=True):
        p = 2 * stats.norm.sf(abs(z))
        if p < settings.alpha / m:
            where.append(
                {
                    "observable": obs,
                    "condition": cond,
                    "phase": ph,
                    "x_range_m": _x_range(ph, windows.get(cond), xmax.get(cond), settings),
                    "size": float(r),
                    "z": float(z),
                    "p": float(p),
                }
            )
    trends = []
    for obs in sorted({k[1] for k in res.keys}):
        phase = "steady" if obs in FORCE or obs == "vertical_over_draught" else "value"
        sel = [i for i, k in enumerate(res.keys) if k[1] == obs and k[2] == phase]
        if len(sel) < 3:
            continue
        conds = [res.keys[i][0] for i in sel]
        for var in sorted({v for c in conds for v in condition_values.get(c, {})}):
            x = np.array([condition_values.get(c, {}).get(var, np.nan) for c in conds], float)
            if not np.isfinite(x).all() or np.ptp(x) == 0:
                continue
            fit = wls_known_scatter(res.r[sel], x, 1 / res.se[sel] ** 2)
            p = float(fit.pvalues[1])
            if p < settings.alpha:
                trends.append(
                    {
                        "observable": obs,
                        "variable": var,
                        "slope_per_unit": float(fit.params[1]),
                        "p": p,
                        "phase": phase,
                    }
                )
    return where, trends


def _x_range(phase: str, window, x_max, settings: DiagnosisSettings) -> list[float] | None:
    if window is None or x_max is None:
        return None
    if phase == "approach":
        return [None, 0.0]  # from wherever the recording starts
    if phase == "slope":
        return list(window)
    spans = phases(window, x_max, settings)
    return list(spans[phase]) if phase in spans else None


def time_shift_s(rec: pd.DataFrame, sim: pd.DataFrame, speed_m_s: float, col: str = "Fx_N") -> float:
    """Delay (s) of the recorded trace's rise behind the simulated one: the travel at
    which each first reaches half its final-half mean, over the speed (positive: the
    recording responds later, as a slow load cell or a soft frame would)."""

    def half_rise(tr: pd.DataFrame) -> float:
        tr = tr[tr.x_m >= 0].sort_values("x_m")
        x, f = tr.x_m.to_numpy(), tr[col].to_numpy()
        if not len(f):
            return math.nan
        level = np.mean(f[len(f) // 2 :])
        if not np.isfinite(level) or level == 0:
            return math.nan
        above = np.nonzero(f >= 0.5 * level)[0] if level > 0 else np.nonzero(f <= 0.5 * level)[0]
        return float(x[above[0]]) if len(above) else math.nan

    return (half_rise(rec) - half_rise(sim)) / speed_m_s


def mean_trace(traces: list[pd.DataFrame], points: int = 300) -> pd.DataFrame:
    """The mean of several traces on a common travel grid (m)."""
    grid = np.linspace(max(t.x_m.min() for t in traces), min(t.x_m.max() for t in traces), points)
    out = {"x_m": grid}
    for col in FORCE.values():
        if all(col in t for t in traces):
            out[col] = np.mean([np.interp(grid, t.x_m, t[col]) for t in traces], axis=0)
    return pd.DataFrame(out)
