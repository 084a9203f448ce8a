"""Operational reliability (the paper's title): how likely a design is to leave its limits when the
load, the oil or the valves differ from nominal.

The circuit declares `robustness: {tolerances: {PARAM: {distribution, ...}}, limits: {METRIC:
{max|min}}, seed}`. Samples are drawn by scrambled Sobol' quasi-Monte Carlo (scipy.stats.qmc), run
in parallel and appended to evaluations.csv as they finish (a resumed run reads them back and ends
with the identical result). Each limit's probability of being left comes with its exact
(Clopper-Pearson) 95 % interval; first-order sensitivities are SALib's given-data estimator (the
S1 of its delta method) on the same samples, so no special design is needed and every sample serves
both. (SALib's RBD-FAST, also given-data, read 0.17 for a normal bulk modulus that a binned
correlation ratio and delta both put at 0.01: it assumes uniform inputs.)
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from statistics import NormalDist

import numpy as np

from ..read.circuit import si_at
from ..errors import HydroError
from .metrics import bound_quantity

DISTRIBUTIONS = {"uniform": ("min", "max"), "normal": ("mean", "sd"), "triangular": ("min", "mode", "max")}
# the section's keys: what they hold (the reference in docs/ is made from this)
SETTINGS = {"tolerances": "NAME: {distribution, ...}: a circuit parameter or component.param drawn from a distribution",
            "limits": "METRIC: {min, max}: the declared metric's limits, whose probability of being left is estimated",
            "seed": "whole number: the scrambled Sobol' sequence's seed (reproducible runs)"}


@dataclass(frozen=True)
class Tolerance:
    name: str                 # a circuit parameter or component.param
    distribution: str
    args: tuple[float, ...]   # SI, in the order of DISTRIBUTIONS
    lo: float                 # the parameter's physical range: a normal tail is cut there
    hi: float

    def value(self, u: float) -> float:
        """The value at quantile u in (0, 1)."""
        d, a = self.distribution, self.args
        if d == "uniform":
            x = a[0] + u * (a[1] - a[0])
        elif d == "normal":
            x = NormalDist(a[0], a[1]).inv_cdf(min(max(u, 1e-12), 1 - 1e-12))
        else:   # triangular: the inverse of its piecewise-quadratic CDF
            lo, mode, hi = a
            c = (mode - lo) / (hi - lo)
            x = lo + math.sqrt(u * (hi - lo) * (mode - lo)) if u < c else hi - math.sqrt((1 - u) * (hi - lo) * (hi - mode))
        return min(max(x, self.lo), self.hi)

    def support(self) -> tuple[float, float]:
        a = self.args
        if self.distribution == "normal":
            return max(a[0] - 3 * a[1], self.lo), min(a[0] + 3 * a[1], self.hi)
        return a[0], a[-1]


@dataclass(frozen=True)
class Limit:
    metric: str
    kind: str      # "max" (left when above) or "min"
    value: float   # in the metric's reported unit

    def left(self, m: dict | None) -> bool:
        """A failed simulation counts as leaving every limit (it proves nothing about the design)."""
        if m is None:
            return True
        return m[self.metric] > self.value if self.kind == "max" else m[self.metric] < self.value


@dataclass(frozen=True)
class RobustnessSpec:
    tolerances: tuple[Tolerance, ...]
    limits: tuple[Limit, ...]
    seed: int


def read_robustness_spec(model, metrics: dict) -> RobustnessSpec:
    spec = model.spec
    src, sec = spec.source, spec.sections.get("robustness")
    if not isinstance(sec, dict):
        raise HydroError("no 'robustness:' section; hydro robustness needs tolerances (a distribution per "
                         "parameter) and limits on declared metrics (see circuits/crane.yaml)", src.filename)
    unknown = set(sec) - set(SETTINGS)
    if unknown:
        k = sorted(unknown)[0]
        from ..rules import did_you_mean
        raise src.error(("robustness", k), f"unknown robustness setting '{k}'{did_you_mean(k, SETTINGS)}; "
                        f"settings: {', '.join(SETTINGS)}")
    tols = sec.get("tolerances")
    if not isinstance(tols, dict) or not tols:
        raise src.error(("robustness", "tolerances"), "tolerances is a mapping PARAM: {distribution: ..., ...}")
    limits = sec.get("limits")
    if not isinstance(limits, dict) or not limits:
        raise src.error(("robustness", "limits"), "limits is a mapping METRIC: {max: ...} (or min)")
    seed = sec.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise src.error(("robustness", "seed"), f"seed is a whole number ≥ 0, got {seed!r}")
    return RobustnessSpec(tuple(_tolerance(model, name, body) for name, body in tols.items()),
                          tuple(_limit(src, name, body, metrics) for name, body in limits.items()), seed)


def _param(model, name):
    """(quantity, lo, hi) of a circuit parameter or component.param."""
    lay = model.layout
    targets = lay.targets(name)
    if not targets:
        return None
    p = lay.params[targets[0]]
    return p.quantity, p.lo, p.hi


def _tolerance(model, name, body) -> Tolerance:
    src = model.spec.source
    path = ("robustness", "tolerances", name)
    info = _param(model, name)
    if info is None:
        from ..rules import did_you_mean
        raise src.error(path, f"no parameter '{name}' in the circuit (a $parameter or component.param)"
                        f"{did_you_mean(name, [*model.spec.parameters, *model.layout.params])}")
    fixed = model.spec.fixed_at_compile(name)
    if fixed:
        raise src.error(path, f"a tolerance cannot vary it: {fixed}")
    if not isinstance(body, dict) or "distribution" not in body:
        kinds = "; ".join(f"{d} {{{', '.join(a)}}}" for d, a in DISTRIBUTIONS.items())
        raise src.error(path, f"tolerance '{name}' needs a distribution: {kinds}")
    dist = body["distribution"]
    if dist not in DISTRIBUTIONS:
        raise src.error(path + ("distribution",), f"unknown distribution {dist!r}; one of {', '.join(DISTRIBUTIONS)}")
    keys = DISTRIBUTIONS[dist]
    extra = set(body) - {"distribution", *keys}
    if extra or any(k not in body for k in keys):
        raise src.error(path, f"a {dist} tolerance is {{distribution, {', '.join(keys)}}}")
    quantity, lo, hi = info
    args = tuple(si_at(src, path + (k,), body[k], quantity) for k in keys)
    if not all(math.isfinite(a) for a in args):
        raise src.error(path, f"tolerance '{name}': its values must be finite")
    ordered = args if dist != "normal" else (args[0] - 1e-300, args[0] + 1e-300)
    if dist == "normal" and not args[1] > 0:
        raise src.error(path + ("sd",), "the standard deviation must be positive")
    if dist != "normal" and not (list(ordered) == sorted(ordered) and ordered[0] < ordered[-1]):
        raise src.error(path, f"a {dist} tolerance needs {' ≤ '.join(keys)} with min < max")
    if min(ordered) < lo or max(ordered) > hi:
        raise src.error(path, f"tolerance '{name}' reaches outside the parameter's range [{lo:g}, {hi:g}] (SI)")
    return Tolerance(name, dist, args, lo, hi)


def _limit(src, name, body, metrics) -> Limit:
    path = ("robustness", "limits", name)
    if name not in metrics:
        raise src.error(path, f"no metric '{name}' declared (metrics: {', '.join(metrics)})")
    if not isinstance(body, dict) or len(body) != 1 or next(iter(body)) not in ("max", "min"):
        raise src.error(path, f"limit '{name}' is {{max: VALUE}} or {{min: VALUE}}")
    kind, raw = next(iter(body.items()))
    quantity, scale = bound_quantity(metrics[name])
    value = si_at(src, path + (kind,), raw, quantity) / scale
    return Limit(name, kind, value)


def draw(rspec: RobustnessSpec, n: int) -> list[dict]:
    """n parameter sets by scrambled Sobol' points (seeded: the same n give the same sets)."""
    import warnings

    from scipy.stats import qmc
    sampler = qmc.Sobol(len(rspec.tolerances), scramble=True, seed=rspec.seed)
    with warnings.catch_warnings():   # any n is allowed; a power of two balances best
        warnings.simplefilter("ignore")
        u = sampler.random(n)
    return [{t.name: t.value(float(x)) for t, x in zip(rspec.tolerances, row)} for row in u]


def clopper_pearson(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """The exact binomial interval for k events in n trials."""
    from scipy.stats import beta
    a = 1 - level
    lo = 0.0 if k == 0 else float(beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(1 - a / 2, k + 1, n - k))
    return lo, hi


def sensitivities(rspec: RobustnessSpec, samples: list[dict], results: list[dict | None], names) -> dict:
    """First-order indices S1 (SALib, given data) of each metric on each tolerance; None if too few samples."""
    import contextlib
    import io
    import warnings
    ok = [i for i, m in enumerate(results) if m is not None]
    if len(ok) < 64:
        return {n: None for n in names}
    from SALib.analyze import delta
    problem = {"num_vars": len(rspec.tolerances), "names": [t.name for t in rspec.tolerances],
               "bounds": [list(t.support()) for t in rspec.tolerances]}
    x = np.array([[samples[i][t.name] for t in rspec.tolerances] for i in ok])
    out = {}
    for name in names:
        y = np.array([results[i][name] for i in ok])
        if np.ptp(y) == 0:
            out[name] = {t.name: 0.0 for t in rspec.tolerances}
            continue
        # its bin-merge notices are not the user's: SALib resets the warning filters inside (to
        # "once") and replaces the formatter for good, so both are put back and nothing is shown
        fmt = warnings.formatwarning
        with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
            warnings.showwarning = lambda *args, **kwargs: None
            s1 = delta.analyze(problem, x, y, num_resamples=10, seed=rspec.seed)["S1"]
        warnings.formatwarning = fmt
        out[name] = {t.name: float(max(0.0, v)) for t, v in zip(rspec.tolerances, s1)}
    return out


def summarise(rspec: RobustnessSpec, samples, results, units: dict) -> dict:
    n = len(samples)
    metrics = {}
    for lim in rspec.limits:
        k = sum(lim.left(m) for m in results)
        lo, hi = clopper_pearson(k, n)
        metrics[lim.metric] = {"limit": {lim.kind: lim.value, "unit": units.get(lim.metric, "")},
                               "probability": k / n, "interval": [lo, hi], "left": k}
    failed = sum(m is None for m in results)
    return {"samples": n, "failed_simulations": failed, "metrics": metrics,
            "tolerances": {t.name: {"distribution": t.distribution, "args_si": list(t.args)} for t in rspec.tolerances},
            "sensitivities": sensitivities(rspec, samples, results, [lim.metric for lim in rspec.limits])}
