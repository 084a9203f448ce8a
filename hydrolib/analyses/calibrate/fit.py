"""Robust least squares with the simulation in the loop: several starts, standard errors.

Residuals are (model − measured)/σ per signal, σ the noise level (declared, or estimated from the
data), so signals in bar and in mm weigh alike. The Jacobian is a forward difference whose columns
run as one parallel batch; its step (1e-3 of each parameter's scale) is far above the solver's own
error (rtol 1e-6), so it measures the model, not the step-size controller.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...errors import HydroError
from .compare import FIT_OPTIONS, predict_batch

FAILED = 1e3   # residual (in σ) of every sample of a failed simulation: finite, so the fit backs off
STEP = 1e-3    # forward-difference step, relative to each parameter's scale
# The fits stop at a relative change of TOL in their cost or step (least_squares' ftol, xtol). A
# fit whose model is far from the data (the real seal: residuals of 100 σ, where soft_l1 is nearly
# an L1 cost) crawls at ~1e-6 of its cost a step: at 1e-8, 20 of the seal's 48 fits ran so to
# max_nfev and the three-record seal took 39.0 s; at 1e-7 16.3 s, the same law, its coefficient
# equal to 1e-9. At 1e-6 (15.2 s) a leave-one-record-out check of the seal's bench let a direction
# friction in (bench/README.md)
TOL = 1e-7
KEPT = 4       # a local fit keeps its last points' simulations (the solution is one of them)


@dataclass(frozen=True)
class FitParam:
    name: str           # a circuit parameter (`psi`) or a qualified one (`cylinder.static_friction`)
    quantity: str
    lo: float
    hi: float
    start: float

    @property
    def scale(self) -> float:
        if self.start:
            return abs(self.start)
        span = self.hi - self.lo
        return span / 100 if np.isfinite(span) and span > 0 else 1.0


def noise_level(x: np.ndarray) -> float:
    """σ of white sensor noise on a smooth signal: MAD of the second difference (variance 6σ²)."""
    d2 = np.diff(x[np.isfinite(x)], 2)
    if d2.size < 3:
        return 0.0
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / np.sqrt(6.0))


BLOCKS = 8   # held-out check: each record cut into 8 time blocks, fitted on 4 and judged on the others


def block_rows(size: int, which: str | None) -> np.ndarray:
    """Rows of one record in the fitted ("fit": blocks 0, 2, 4, 6) or the held-out ("test": 1, 3, 5,
    7) time blocks; all rows for None. Interleaved, so both halves see every part of the cycle."""
    if which is None:
        return np.ones(size, bool)
    block = (np.arange(size) * BLOCKS) // max(size, 1)
    return (block % 2 == 0) if which == "fit" else (block % 2 == 1)


@dataclass
class Residuals:
    """The weighted residual vector of a parameter set, over every experiment and signal (or over
    the fitted or held-out time blocks only: `rows`)."""
    model: object
    experiments: list
    params: list[FitParam]
    theta0: np.ndarray
    sigma: dict[str, float]
    rows: str | None = None

    def __post_init__(self):
        lay = self.model.layout
        self.index = [[lay.param_index[q] for q in lay.bindings.get(p.name, [p.name])] for p in self.params]
        self.masks = [{n: np.isfinite(v) & block_rows(v.size, self.rows) for n, v in e.outputs.items()}
                      for e in self.experiments]
        self.n = int(sum(m.sum() for ms in self.masks for m in ms.values()))

    def theta(self, values) -> np.ndarray:
        th = self.theta0.copy()
        for idx, v in zip(self.index, values):
            th[idx] = v
        return th

    def segments(self, preds) -> list[tuple[int, str, np.ndarray]]:
        """(experiment, signal, weighted residual) in a fixed order; a failed run gives FAILED."""
        out = []
        for k, (exp, pred) in enumerate(zip(self.experiments, preds)):
            for name, meas in exp.outputs.items():
                ok = self.masks[k][name]
                r = np.full(ok.sum(), FAILED) if pred is None else (pred[name][ok] - meas[ok]) / self.sigma[name]
                out.append((k, name, r))
        return out

    def vector(self, preds) -> np.ndarray:
        return np.concatenate([r for _, _, r in self.segments(preds)])

    def predictions(self, values) -> list:
        """The outputs only (a batch of one: no records pass where the outputs are states)."""
        th = self.theta(values)[None, :]
        return [predict_batch(self.model, exp, th)[0] for exp in self.experiments]

    def batch(self, values_list, options=FIT_OPTIONS) -> list[np.ndarray]:
        thetas = np.array([self.theta(v) for v in values_list])
        per_exp = [predict_batch(self.model, exp, thetas, options) for exp in self.experiments]
        return [self.vector([per_exp[k][i] for k in range(len(self.experiments))]) for i in range(len(values_list))]


@dataclass
class FitResult:
    params: list[FitParam]
    values: np.ndarray
    stderr: np.ndarray
    rss: float                 # Σ r² of the weighted residuals
    n: int
    nfev: int
    success: bool
    preds: list = field(default_factory=list)
    segments: list = field(default_factory=list)
    jac: np.ndarray | None = None       # at the solution, in scaled parameters
    scale: np.ndarray | None = None

    def with_n_eff(self, n_eff: float) -> "FitResult":
        """Standard errors recomputed for n_eff independent samples (autocorrelated residuals)."""
        if self.jac is not None:
            self.stderr = _stderr(self.jac, self.rss, self.n, n_eff) * self.scale
        return self


def fit(res: Residuals, starts: int = 3, seed: int = 0, n_eff: float | None = None,
        also_from: list | None = None, loss: str = "soft_l1", parallel: bool = False) -> FitResult:
    """Best of `starts` robust fits: the declared values first, then random points in the bounds,
    then any parameter sets in `also_from` (SI). loss="linear": plain least squares, the estimator
    the BIC's RSS judges (the sparse term uses it: a robust loss may trade RSS for its own cost).
    parallel: the starts on threads of their own, one each (each is deterministic and the first
    best is kept, so the result is the serial one); for a fit that no other thread pool is running."""
    if not res.params:
        preds = res.predictions([])
        r = res.vector(preds)
        return FitResult([], np.array([]), np.array([]), float(r @ r), res.n, 1, True, preds, res.segments(preds))
    scale = np.array([p.scale for p in res.params])
    lo, hi = np.array([p.lo for p in res.params]) / scale, np.array([p.hi for p in res.params]) / scale
    x0s = _starts(res.params, scale, lo, hi, starts, seed, also_from)
    one = lambda x0: _local_fit(res, x0, scale, lo, hi, loss)   # noqa: E731
    if parallel and len(x0s) > 1:
        from ...compile.csolver import map_threads
        runs = map_threads(one, x0s, len(x0s), pool="starts")
    else:
        runs = [one(x0) for x0 in x0s]
    best, nfev = None, 0
    for r, rss, jac, n, preds in runs:
        nfev += n
        if best is None or rss < best[1]:
            best = (r, rss, jac, preds)
    r, rss, jac, preds = best
    values = r.x * scale
    j = jac(r.x)
    return FitResult(res.params, values, _stderr(j, rss, res.n, n_eff) * scale, rss, res.n, nfev,
                     bool(r.success), preds, res.segments(preds), j, scale)


def _local_fit(res: Residuals, x0, scale, lo, hi, loss):
    """One robust local fit from x0 (scaled): (scipy's result, its RSS, its Jacobian, evaluations,
    the predictions at its solution). The last few points' simulations and the last Jacobian are
    kept: the solution's predictions, residual and Jacobian (for the standard errors) are then
    those the fit already made, where making them again cost p + 2 simulations a fit."""
    memo: dict[bytes, tuple] = {}      # x -> (predictions, weighted residual)
    last_jac: dict[bytes, np.ndarray] = {}

    def evaluate(x):
        key = x.tobytes()
        if key not in memo:
            if len(memo) >= KEPT:
                memo.pop(next(iter(memo)))
            preds = res.predictions(x * scale)
            memo[key] = (preds, res.vector(preds))
        return memo[key]

    def fun(x):
        return evaluate(x)[1]

    def jac(x):
        key = x.tobytes()
        if key not in last_jac:
            f0 = fun(x)
            h = STEP * np.maximum(np.abs(x), 1e-2)
            h = np.where(x + h > hi, -h, h)     # step inward at an upper bound
            cols = res.batch([(x + h[j] * np.eye(len(x))[j]) * scale for j in range(len(x))])
            last_jac.clear()
            last_jac[key] = np.column_stack([(c - f0) / h[j] for j, c in enumerate(cols)])
        return last_jac[key].copy()     # a copy: the trust region scales its Jacobian in place

    from scipy.optimize import least_squares   # here: reading a calibration: section (every load) needs none
    r = least_squares(fun, x0, jac=jac, bounds=(lo, hi), loss=loss, f_scale=3.0,
                      x_scale="jac", xtol=TOL, ftol=TOL, gtol=1e-8, max_nfev=60)
    preds, raw = evaluate(r.x)
    return r, float(raw @ raw), jac, int(r.nfev) + int(r.njev or 0) * len(x0), preds


def _starts(params, scale, lo, hi, starts, seed, also_from) -> list[np.ndarray]:
    """Scaled starting points: the declared values, random points in the bounds, then also_from
    (starts=0: also_from alone, where a scan has already weighed the declared values)."""
    rng = np.random.default_rng(seed)
    declared = np.clip(np.array([p.start for p in params]) / scale, lo, hi)
    x0s = [declared] if starts > 0 or not also_from else []
    for _ in range(starts - 1):
        a, b = np.where(np.isfinite(lo), lo, declared - 1), np.where(np.isfinite(hi), hi, declared + 1)
        x0s.append(a + rng.random(len(a)) * (b - a))
    return x0s + [np.clip(np.asarray(v, float) / scale, lo, hi) for v in also_from or []]


def _stderr(j: np.ndarray, rss: float, n: int, n_eff: float | None) -> np.ndarray:
    """sqrt(diag(s² (JᵀJ)⁻¹)), inflated by n/n_eff for autocorrelated residuals."""
    p = j.shape[1]
    s2 = rss / max(n - p, 1) * (n / n_eff if n_eff else 1.0)
    try:
        cov = np.linalg.inv(j.T @ j) * s2
    except np.linalg.LinAlgError:
        return np.full(p, np.inf)
    return np.sqrt(np.clip(np.diag(cov), 0, None))


def check_bounds(param: FitParam, declared_lo: float, declared_hi: float, where: str) -> None:
    if param.lo < declared_lo or param.hi > declared_hi or not param.lo < param.hi:
        raise HydroError(f"fit bounds of '{param.name}' [{param.lo:g}, {param.hi:g}] must lie inside its "
                         f"range [{declared_lo:g}, {declared_hi:g}] and be increasing", where)
