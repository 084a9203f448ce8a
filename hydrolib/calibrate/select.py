"""Forward selection of missing effects from the catalogue, by BIC with an honest sample count.

Each round refits the model once per candidate (every effect that is off, on every component that
has it), with the candidate's parameters added to the fit. Candidates are ranked by
BIC = n_eff·ln(RSS/n) + k·ln(n_eff), where n_eff corrects the sample count for the autocorrelation
of the current model's residual (a structured residual carries far fewer independent samples than
it has rows). The best is accepted only if it lowers the BIC by more than `threshold` (10: "very
strong" evidence, Kass & Raftery 1995) and, refitted on half the time blocks of every record, also
lowers the error on the other half (data it was not fitted on); rounds repeat until none does. Data the declared model
already explains leave a white residual, where no extra parameter can pay its ln(n) price.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from .fit import FitParam, Residuals, fit
from .residual import n_effective

THRESHOLD = 10.0


RIVAL = 10.0   # ΔBIC below which two explanations cannot be told apart on these data


@dataclass(frozen=True)
class Candidate:
    component: str
    type: str
    effect: str
    params: tuple[FitParam, ...]
    reveal: str = ""

    @property
    def switch(self) -> str:
        return f"{self.component}.{self.effect}.on"


def candidates(model, theta) -> list[Candidate]:
    """Every catalogue effect that is off in theta, with its fittable parameters."""
    spec, lay, out = model.spec, model.layout, []
    for comp in [spec.fluid, *spec.components.values()]:
        for eff in comp.effects:
            if not eff.candidate:
                continue
            switch = f"{comp.name}.{eff.name}.on"
            if switch not in lay.param_index or theta[lay.param_index[switch]] > 0.5:
                continue
            # start at a tenth of the declared typical value (above the lower bound): the candidate
            # begins as a small change of the current model, and the fit grows it if the data ask
            params = tuple(FitParam(q, p.quantity, p.lo, p.hi,
                                    max(p.lo, 0.1 * float(theta[lay.param_index[q]])) if p.lo < p.default else p.default)
                           for p in eff.params if p.fit for q in [f"{comp.name}.{eff.name}.{p.name}"])
            out.append(Candidate(comp.name, comp.type, eff.name, params, eff.reveal))
    return out


def bic(rss: float, n: int, n_eff: float, k: int) -> float:
    return n_eff * math.log(max(rss, 1e-300) / n) + k * math.log(n_eff)


@dataclass
class Trial:
    candidate: Candidate
    result: object          # FitResult
    bic: float
    delta_bic: float
    round: int
    accepted: bool = False
    at_bound: str = ""      # the parameter whose fit ended at a bound of its range ("" if none)
    held_out: tuple | None = None   # (RSS before, RSS after) on the held-out time blocks, when checked
    inclusion: float | None = None  # bootstrap share of resampled records on which it is still taken
    partner: Candidate | None = None   # a pair: the second effect, switched on with `candidate`
    rivals: list = field(default_factory=list)   # Trials within RIVAL of this one, when accepted


SCAN_POINTS = 9   # per parameter: a log grid two decades either side of the declared typical value


def scan_grid(p) -> np.ndarray:
    """Values of one effect parameter to try: logarithmic around its typical value (its start
    ×10), both signs where the range allows, clipped to the range."""
    typical = abs(p.start) * 10 if p.start else max(abs(p.lo), abs(p.hi), 1.0) * 1e-2
    mags = np.geomspace(typical * 1e-2, typical * 1e2, SCAN_POINTS)
    vals = np.concatenate([mags, -mags]) if p.lo < 0 else mags
    return np.unique(np.clip(vals, p.lo, p.hi))


def scan(res, c: Candidate, current: list[float]):
    """The best point of a grid over c's parameters (the others at their current fit), in SI;
    None if the grid is empty. One parallel batch of simulations."""
    grids = [scan_grid(p) for p in c.params]
    if not grids:
        return None
    points = [list(current) + list(v) for v in itertools.product(*grids)]
    rss = [float(r @ r) for r in res.batch(points)]
    return points[int(np.argmin(rss))]


def at_bound(r, n_base: int) -> str:
    """The candidate's parameter (after the n_base existing ones) that ended at a bound, if any."""
    for p, v in list(zip(r.params, r.values))[n_base:]:
        span = p.hi - p.lo
        if not np.isfinite(span):
            continue
        near_hi, near_lo = p.hi - v < 1e-4 * span, v - p.lo < 1e-4 * span
        if near_hi or (near_lo and p.lo != 0):   # at zero, the effect has simply vanished: BIC's call
            return p.name
    return ""


def with_values(res: Residuals, values) -> list[FitParam]:
    """The same fit parameters, starting from fitted values."""
    return [FitParam(p.name, p.quantity, p.lo, p.hi, float(v)) for p, v in zip(res.params, values)]


class EffectSelection:
    """Fit the declared model, then add catalogue effects while the BIC says they are worth it.

    Configuration in the constructor, work in `fit(experiments)`, results with a trailing
    underscore: before_/after_ (FitResult), theta_before_/theta_after_, selected_ (Candidates),
    trials_ (every refit, all rounds), bic_before_, n_eff_before_.
    effects: "auto" (the whole catalogue), "none", or a list of "component.effect" to try.
    """

    def __init__(self, model, params, theta0, sigma, *, effects="auto", starts=3, seed=0,
                 threshold=THRESHOLD, progress=None):
        self.model, self.params, self.theta0, self.sigma = model, list(params), theta0.copy(), sigma
        self.effects, self.starts, self.seed, self.threshold, self.progress = effects, starts, seed, threshold, progress

    def fit(self, experiments) -> "EffectSelection":
        self.experiments = experiments
        res = Residuals(self.model, experiments, self.params, self.theta0.copy(), self.sigma)
        base = fit(res, starts=self.starts, seed=self.seed)
        n_eff = n_effective(base.segments)
        base.with_n_eff(n_eff)
        self.before_ = self.after_ = base
        self.theta_before_ = self.theta_after_ = res.theta(base.values)
        self.bic_before_, self.n_eff_before_ = bic(base.rss, base.n, n_eff, len(self.params)), n_eff
        self.selected_, self.trials_ = [], []
        self._first = {p.name: p.start for p in self.params}   # declared (or small-effect) starts
        current_res, current_bic = res, self.bic_before_
        for rnd in range(1, 20):
            pool = [c for c in candidates(self.model, self.theta_after_) if _wanted(c, self.effects)]
            if not pool:
                break
            trials = [self._try(c, current_res, n_eff, current_bic, rnd) for c in pool]
            leader, leader_res = min(trials, key=lambda tr: tr[0].bic)
            self._polish(leader, leader_res, n_eff, current_bic)
            self.trials_ += [t for t, _ in trials]
            # an effect whose fit ends at a bound of its range explains nothing physical: not taken
            usable = [(t, r) for t, r in trials if not t.at_bound]
            if not usable:
                break
            best, best_res = min(usable, key=lambda tr: tr[0].bic)
            if best.delta_bic >= -self.threshold:
                # no effect pays alone: two together may (a pair of the three best singles)
                pairs = [self._try_pair(a, b, current_res, n_eff, current_bic, rnd)
                         for (a, _), (b, _) in itertools.combinations(sorted(usable, key=lambda tr: tr[0].bic)[:3], 2)]
                self.trials_ += [t for t, _ in pairs]
                pairs = [(t, r) for t, r in pairs if not t.at_bound and t.delta_bic < -self.threshold]
                if not pairs:
                    break
                best, best_res = min(pairs, key=lambda tr: tr[0].bic)
            best.held_out = self._held_out(best, best_res, current_res)
            if best.held_out[1] >= best.held_out[0]:   # it only fits the data it was fitted on
                break
            best.accepted = True
            best.inclusion = inclusion_probability(self.after_.segments, best.result.segments, n_eff,
                                                   len(best_res.params) - len(current_res.params), self.threshold,
                                                   self.seed)
            # explanations the data cannot tell from the one taken: reported beside it, with the
            # experiment that would separate them (the effects' own `reveal`)
            best.rivals = [t for t, _ in usable if t is not best and t.bic - best.bic < RIVAL
                           and t.delta_bic < -self.threshold]
            taken = [best.candidate] + ([best.partner] if best.partner else [])
            self._first.update({p.name: p.start for c in taken for p in c.params})
            self.selected_ += taken
            current_res, self.after_ = best_res, best.result
            self.theta_after_ = best_res.theta(best.result.values)
            n_eff = n_effective(best.result.segments)     # the next round is judged on the new residual
            current_bic = bic(best.result.rss, best.result.n, n_eff, len(best_res.params))
        return self

    def _try(self, c: Candidate, current_res, n_eff, current_bic, rnd):
        """Refit with candidate c switched on, from c's small start and from the best point of a
        scan over c's parameters: an effect that shifts the phase of an oscillation (entrained air)
        has a multimodal error, which a local fit from a small start cannot cross."""
        th = self.theta_after_.copy()
        th[self.model.layout.param_index[c.switch]] = 1.0
        base = with_values(current_res, self.after_.values)
        res = Residuals(self.model, self.experiments, base + list(c.params), th, self.sigma)
        scanned = scan(res, c, [p.start for p in base])
        r = fit(res, starts=1, seed=self.seed, n_eff=n_eff, also_from=[scanned] if scanned is not None else None)
        b = bic(r.rss, r.n, n_eff, len(res.params))
        if self.progress:
            self.progress(f"round {rnd}: {c.component}.{c.effect}")
        trial = Trial(c, r, b, b - current_bic, rnd)
        trial.at_bound = at_bound(r, len(base))
        return trial, res

    def _try_pair(self, a: Trial, b: Trial, current_res, n_eff, current_bic, rnd):
        """Refit with two candidates on, from each one's own fitted values (no scan: their singles
        already found their basins)."""
        th = self.theta_after_.copy()
        for c in (a.candidate, b.candidate):
            th[self.model.layout.param_index[c.switch]] = 1.0
        base = with_values(current_res, self.after_.values)
        k_a = len(a.candidate.params)
        extra = [FitParam(p.name, p.quantity, p.lo, p.hi, float(v)) for p, v in
                 zip(a.candidate.params + b.candidate.params,
                     list(a.result.values[len(base):len(base) + k_a]) + list(b.result.values[len(base):]))]
        res = Residuals(self.model, self.experiments, base + extra, th, self.sigma)
        r = fit(res, starts=1, seed=self.seed, n_eff=n_eff)
        bic_ = bic(r.rss, r.n, n_eff, len(res.params))
        if self.progress:
            self.progress(f"round {rnd}: {a.candidate.effect} with {b.candidate.effect}")
        trial = Trial(a.candidate, r, bic_, bic_ - current_bic, rnd, partner=b.candidate)
        trial.at_bound = at_bound(r, len(base))
        return trial, res

    def _held_out(self, best: Trial, res, current_res) -> tuple[float, float]:
        """(RSS without, RSS with the effect) on the held-out time blocks, each model refitted on
        the other blocks from its fit on all the data."""
        out = []
        for r, values in ((current_res, self.after_.values), (res, best.result.values)):
            params = with_values(r, values)
            half = Residuals(self.model, self.experiments, params, r.theta0, self.sigma, rows="fit")
            got = fit(half, starts=1, seed=self.seed)
            test = Residuals(self.model, self.experiments, params, r.theta0, self.sigma, rows="test")
            v = test.vector(test.predictions(got.values))
            out.append(float(v @ v))
        return out[0], out[1]

    def _polish(self, best: Trial, res, n_eff, current_bic) -> None:
        """Refit the leader also from the declared values: the current fit may have bent a
        parameter to mimic the missing effect (a static friction absorbing entrained air, say)."""
        k = len(best.candidate.params)
        declared = [self._first.get(p.name, p.start) for p in res.params]
        mixed = declared[:len(declared) - k] + list(best.result.values[len(declared) - k:])
        polished = fit(res, starts=1, seed=self.seed, n_eff=n_eff, also_from=[declared, mixed])
        if polished.rss < best.result.rss:
            best.result = polished
            best.bic = bic(polished.rss, polished.n, n_eff, len(res.params))
            best.delta_bic = best.bic - current_bic


BOOT_BLOCKS, BOOT_DRAWS = 20, 400   # blocks per record and signal; bootstrap resamples


def inclusion_probability(before, after, n_eff, k, threshold, seed) -> float:
    """Share of block-bootstrap resamples of the records on which the effect still lowers the BIC by
    more than the threshold: each record and signal cut into 20 time blocks (a block keeps the
    residual's autocorrelation), blocks drawn with replacement, the two fits' residuals compared on
    the same draw. The fits are not repeated (the fitted values held), so this measures how much
    the evidence hangs on a few parts of the data, not the fit's own variability."""
    def blocks(segments):
        return np.concatenate([[float(b @ b) for b in np.array_split(r, BOOT_BLOCKS)] for _, _, r in segments])
    rb, ra = blocks(before), blocks(after)
    rng = np.random.default_rng(seed)
    draws = rng.integers(0, rb.size, (BOOT_DRAWS, rb.size))
    delta = n_eff * np.log(np.maximum(ra[draws].sum(1), 1e-300) / np.maximum(rb[draws].sum(1), 1e-300)) \
        + k * math.log(n_eff)
    return float(np.mean(delta < -threshold))


def _wanted(c: Candidate, effects) -> bool:
    if effects == "auto":
        return True
    if effects == "none":
        return False
    return f"{c.component}.{c.effect}" in effects or c.effect in effects
