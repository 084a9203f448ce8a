"""Forward selection of missing effects from the catalogue, by BIC with an honest sample count.

Each round refits the model once per candidate (every effect that is off, on every component that
has it), with the candidate's parameters added to the fit. Candidates are ranked by
BIC = n_eff·ln(RSS/n) + k·ln(n_eff), where n_eff corrects the sample count for the autocorrelation
of the current model's residual (a structured residual carries far fewer independent samples than
it has rows). The best is accepted only if it lowers the BIC by more than `threshold` (10: "very
strong" evidence, Kass & Raftery 1995); rounds repeat until none does. Data the declared model
already explains leave a white residual, where no extra parameter can pay its ln(n) price.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .fit import FitParam, Residuals, fit
from .residual import n_effective

THRESHOLD = 10.0


@dataclass(frozen=True)
class Candidate:
    component: str
    type: str
    effect: str
    params: tuple[FitParam, ...]

    @property
    def switch(self) -> str:
        return f"{self.component}.{self.effect}.on"


def candidates(model, theta) -> list[Candidate]:
    """Every catalogue effect that is off in theta, with its fittable parameters."""
    spec, lay, out = model.spec, model.layout, []
    for comp in [spec.fluid, *spec.components.values()]:
        for eff in comp.effects:
            switch = f"{comp.name}.{eff.name}.on"
            if switch not in lay.param_index or theta[lay.param_index[switch]] > 0.5:
                continue
            # start at a tenth of the declared typical value (above the lower bound): the candidate
            # begins as a small change of the current model, and the fit grows it if the data ask
            params = tuple(FitParam(q, p.quantity, p.lo, p.hi,
                                    max(p.lo, 0.1 * float(theta[lay.param_index[q]])) if p.lo < p.default else p.default)
                           for p in eff.params if p.fit for q in [f"{comp.name}.{eff.name}.{p.name}"])
            out.append(Candidate(comp.name, comp.type, eff.name, params))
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


@dataclass
class Selection:
    before: object                          # FitResult of the declared model
    after: object                           # FitResult with the selected effects
    theta_after: object
    theta_before: object = None
    selected: list[Candidate] = field(default_factory=list)
    trials: list[Trial] = field(default_factory=list)
    bic_before: float = 0.0
    n_eff_before: float = 0.0


def with_values(res: Residuals, values) -> list[FitParam]:
    """The same fit parameters, starting from fitted values."""
    return [FitParam(p.name, p.quantity, p.lo, p.hi, float(v)) for p, v in zip(res.params, values)]


def forward_selection(model, experiments, params, theta0, sigma, *, effects="auto", starts=3, seed=0,
                      threshold=THRESHOLD, progress=None) -> Selection:
    """Fit the declared model, then add effects while the BIC says they are worth it.

    effects: "auto" (the whole catalogue), "none", or a list of "component.effect" to try.
    """
    res = Residuals(model, experiments, list(params), theta0.copy(), sigma)
    base = fit(res, starts=starts, seed=seed)
    n_eff = n_effective(base.segments)
    base.with_n_eff(n_eff)
    sel = Selection(base, base, res.theta(base.values), res.theta(base.values),
                    bic_before=bic(base.rss, base.n, n_eff, len(params)), n_eff_before=n_eff)
    current, current_bic, current_res = base, sel.bic_before, res
    first = {p.name: p.start for p in params}     # the declared (or small-effect) starting values
    for rnd in range(1, 20):
        pool = [c for c in candidates(model, sel.theta_after) if _wanted(c, effects)]
        if not pool:
            break
        trials = []
        for c in pool:
            th = sel.theta_after.copy()
            th[model.layout.param_index[c.switch]] = 1.0
            trial_res = Residuals(model, experiments, with_values(current_res, current.values) + list(c.params),
                                  th, sigma)
            r = fit(trial_res, starts=1, seed=seed, n_eff=n_eff)
            b = bic(r.rss, r.n, n_eff, len(trial_res.params))
            trials.append((Trial(c, r, b, b - current_bic, rnd), trial_res))
            if progress:
                progress(f"round {rnd}: {c.component}.{c.effect}")
        best, best_res = min(trials, key=lambda tr: tr[0].bic)
        # polish the leader: also start from the declared values, since the current fit may have
        # bent a parameter to mimic the missing effect (a static friction absorbing air, say)
        k = len(best.candidate.params)
        declared = [first.get(p.name, p.start) for p in best_res.params]
        mixed = declared[:len(declared) - k] + list(best.result.values[len(declared) - k:])
        polished = fit(best_res, starts=1, seed=seed, n_eff=n_eff, also_from=[declared, mixed])
        if polished.rss < best.result.rss:
            best.result = polished
            best.bic = bic(polished.rss, polished.n, n_eff, len(best_res.params))
            best.delta_bic = best.bic - current_bic
        sel.trials += [t for t, _ in trials]
        if best.delta_bic >= -threshold:
            break
        best.accepted = True
        first.update({p.name: p.start for p in best.candidate.params})
        sel.selected.append(best.candidate)
        current, current_res = best.result, best_res
        sel.after, sel.theta_after = current, current_res.theta(current.values)
        n_eff = n_effective(current.segments)          # the next round is judged on the new residual
        current_bic = bic(current.rss, current.n, n_eff, len(current_res.params))
    return sel


def _wanted(c: Candidate, effects) -> bool:
    if effects == "auto":
        return True
    if effects == "none":
        return False
    return f"{c.component}.{c.effect}" in effects or c.effect in effects
