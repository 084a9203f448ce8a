"""The candidates of the selection: each catalogue effect that is off, a refit's record (Trial),
and the scans that find a candidate's basin before its fit (select.py runs them)."""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from ...solve.simulate import SolverOptions
from .fit import FitParam, Residuals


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


def sparse_effects(model) -> list[str]:
    """'component.effect' of every dictionary effect (fitted when the catalogue runs out)."""
    return [f"{c.name}.{e.name}" for c in model.spec.components.values() for e in c.effects if e.sparse]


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


INERT = 1e-9   # a candidate that moves no residual by more than this (in σ) anywhere in its range is inert


def probe_points(params) -> list[list[float]]:
    """Each parameter at its start, then at its (finite) minimum and maximum with the others at
    their starts: where a parameter that moves nothing shows it, in one batch."""
    start = [p.start for p in params]
    return [start] + [start[:j] + [v] + start[j + 1:] for j, p in enumerate(params)
                      for v in (p.lo, p.hi) if np.isfinite(v)]


def inert(res: Residuals, values, cands: list[Candidate]) -> list[Candidate]:
    """The candidates that move no compared output on these data, switched on at their start,
    minimum and maximum (the others at `values`): an effect on what the circuit imposes (air in a
    chamber whose pressure the data set, leakage between two imposed pressures). Fitting one
    leaves its parameters free to wander, costs a scan and a fit, and in a pair takes the place of
    one that acts. One batch of simulations per candidate."""
    base, th0 = res.vector(res.predictions(values)), res.theta(values)
    out = []
    for c in cands:
        th = th0.copy()
        th[res.model.layout.param_index[c.switch]] = 1.0
        on = Residuals(res.model, res.experiments, list(c.params), th, res.sigma, res.rows)
        if all(np.max(np.abs(r - base), initial=0.0) <= INERT for r in on.batch(probe_points(c.params))):
            out.append(c)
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
    # with three records or more: per record, (RSS without, RSS with) predicting it from the others
    held_out_records: dict | None = None
    # the records of that check whose refit (with the effect or without) stopped at its evaluation
    # limit before converging: a prediction from wherever it stopped, which the last bit can move
    held_out_stalled: list = field(default_factory=list)
    inclusion: float | None = None  # bootstrap share of resampled records on which it is still taken
    partner: Candidate | None = None   # a pair: the second effect, switched on with `candidate`
    rivals: list = field(default_factory=list)   # Trials within RIVAL of this one, when accepted
    sparse: bool = False    # a sum of dictionary shapes outside the catalogue (EffectSelection._sparse)
    before: tuple | None = None   # sparse: (predictions, theta) of the model it was fitted to, its own theta
    dropped: bool = False   # accepted in its round, then dropped: the sum of shapes explained what it stood in for


# points of the log grid, two decades either side of the declared typical value: per parameter of a
# two-parameter effect; for a one-parameter effect ten a decade (steps of 26 %), since an effect that
# shifts the phase of an oscillation (entrained air) has basins narrower than a factor of 2: on the
# independent crane at ψ = 5, 1.5 % air fitted worse from 1 % and from 3.2 % than no air at all
SCAN_POINTS, SCAN_POINTS_ALONE = 9, 41


# a scan only ranks its points, with no difference quotient to protect: the simulation's own
# tolerance (5e-6: 0.03 bar on the crane, a seventeenth of a typical sensor's noise) is enough, and
# costs a fifth less than the fits' 1e-6
SCAN_OPTIONS = SolverOptions()


def scan_grid(p, points: int = SCAN_POINTS) -> np.ndarray:
    """Values of one effect parameter to try: logarithmic around its typical value (its start
    ×10), both signs where the range allows, clipped to the range."""
    typical = abs(p.start) * 10 if p.start else max(abs(p.lo), abs(p.hi), 1.0) * 1e-2
    mags = np.geomspace(typical * 1e-2, typical * 1e2, points)
    vals = np.concatenate([mags, -mags]) if p.lo < 0 else mags
    return np.unique(np.clip(vals, p.lo, p.hi))


def scan(res, c: Candidate, current: list[float]):
    """(the best point of a grid over c's parameters, the others at `current`, in SI; its RSS),
    None if the grid is empty. One parallel batch of simulations."""
    grids = [scan_grid(p, SCAN_POINTS_ALONE if len(c.params) == 1 else SCAN_POINTS) for p in c.params]
    if not grids:
        return None
    points = [list(current) + list(v) for v in itertools.product(*grids)]
    rss = [float(r @ r) for r in res.batch(points, SCAN_OPTIONS)]
    return points[int(np.argmin(rss))], min(rss)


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


def _wanted(c: Candidate, effects) -> bool:
    if effects == "auto":
        return True
    if effects == "none":
        return False
    return f"{c.component}.{c.effect}" in effects or c.effect in effects
