"""Forward selection of missing effects from the catalogue, by BIC with an honest sample count.

Each round refits the model once per candidate (every effect that is off, on every component that
has it), with the candidate's parameters added to the fit. Candidates are ranked by
BIC = n_eff·ln(RSS/n) + k·ln(n_eff), where n_eff corrects the sample count for the autocorrelation
of the current model's residual (a structured residual carries far fewer independent samples than
it has rows). The best is accepted only if it lowers the BIC by more than `threshold` (10: "very
strong" evidence, Kass & Raftery 1995) and, refitted on half the time blocks of every record, also
lowers the error on the other half (data it was not fitted on); rounds repeat until none does, or
until every residual is white at the sensor's noise (white_at_noise): data the model already
explains leave nothing an extra parameter could explain, only noise it would fit.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from ..simulate import SolverOptions
from .fit import FitParam, Residuals, fit
from .residual import lag1, n_effective

THRESHOLD = 10.0


RIVAL = 10.0   # ΔBIC below which two explanations cannot be told apart on these data
RECORD_GAIN = 0.01   # (chosen) a left-out record is better predicted when its RSS falls by more than 1 %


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


@dataclass(frozen=True)
class Job:
    """One candidate refit as plain values: with the circuit and the data, all it needs."""
    candidates: tuple[Candidate, ...]   # one effect, or a pair switched on together
    base: tuple[FitParam, ...]          # the current fit's parameters, starting at their fitted values
    extra: tuple[FitParam, ...]         # the candidates' parameters, at their starts
    theta: np.ndarray                   # the current fit's θ with the candidates switched on
    declared: tuple[float, ...]         # the base parameters' declared (or small-effect) starts
    sigma: dict
    seed: int
    n_eff: float
    current_bic: float
    round: int
    scan: bool                          # scan the candidate's parameters first (a single effect)

    def residuals(self, model, experiments) -> Residuals:
        return Residuals(model, experiments, [*self.base, *self.extra], self.theta, self.sigma)


def run_job(model, experiments, job: Job) -> Trial:
    """The refit of one job. A single effect starts from the best point of two scans over its
    parameters: an effect that shifts the phase of an oscillation (entrained air) has a
    multimodal error, which a local fit from a small start cannot cross. The small start (a tenth
    of the typical value, the others at their current fit) is a point of the first scan's grid,
    so it is weighed there; a local fit from it as well cost a fifth of a crane calibration and,
    where the scan found better, ended worse. A pair starts from its singles' fitted values."""
    res = job.residuals(model, experiments)
    if job.scan:
        c = job.candidates[0]
        # scanned twice: with the others at their current fit, and at their declared values (the
        # current fit may have bent β or a friction to mimic the missing effect, which moves the
        # candidate's basin: 1.5 % air at ψ = 3 scans to 8 % beside a fitted β of 0.4e9)
        found = [x for x in (scan(res, c, [p.start for p in job.base]), scan(res, c, list(job.declared)))
                 if x is not None]
        if found:   # one local fit, from the better scan
            r = fit(res, starts=0, seed=job.seed, n_eff=job.n_eff, also_from=[min(found, key=lambda x: x[1])[0]])
        else:       # an effect without parameters of its own (cavitation): from the better of the
            # current fit and the declared values, since the current fit may have bent β to mimic it
            # (the paper's crane at ψ = 3 is 100 bar from the data without cavitation: air then won
            # round 1)
            start = better_start(res, [[p.start for p in job.base], list(job.declared)])
            r = fit(res, starts=0, seed=job.seed, n_eff=job.n_eff, also_from=[start])
    else:
        r = fit(res, starts=1, seed=job.seed, n_eff=job.n_eff)
    b = bic(r.rss, r.n, job.n_eff, len(res.params))
    partner = job.candidates[1] if len(job.candidates) > 1 else None
    trial = Trial(job.candidates[0], r, b, b - job.current_bic, job.round, partner=partner)
    trial.at_bound = at_bound(r, len(job.base))
    return trial


def better_start(res: Residuals, points: list) -> list:
    """The point of `points` (SI values of res's parameters) with the lower residual: one batch of
    simulations, where a local fit from each would cost dozens."""
    rss = [float(r @ r) for r in res.batch(points, SCAN_OPTIONS)]
    return points[int(np.argmin(rss))]


class LocalJobs:
    """Jobs on this machine: one thread per core (or `workers`). The simulations inside run in C
    and let go of the GIL, so candidate fits overlap (each is deterministic: the order cannot
    matter)."""

    def __init__(self, workers: int | None = None):
        self.workers = workers

    def close(self) -> None:
        """Nothing to release: the threads are kept for the next calibration."""

    def map(self, model, experiments, jobs, done) -> list[Trial]:
        import os
        from ..csolver import map_threads

        def one(ij):
            trial = run_job(model, experiments, ij[1])
            done(ij[0], trial)
            return trial
        return map_threads(one, list(enumerate(jobs)), self.workers or os.cpu_count() or 1, pool="fits")


class EffectSelection:
    """Fit the declared model, then add catalogue effects while the BIC says they are worth it.

    Configuration in the constructor, work in `fit(experiments)`, results with a trailing
    underscore: before_/after_ (FitResult), theta_before_/theta_after_, selected_ (Candidates),
    trials_ (every refit, all rounds), bic_before_, n_eff_before_, white_after_ (the rounds after
    which every residual was white at the noise, None if they ended otherwise).
    effects: "auto" (the whole catalogue), "none", or a list of "component.effect" to try.
    """

    def __init__(self, model, params, theta0, sigma, *, effects="auto", starts=3, seed=0,
                 threshold=THRESHOLD, progress=None, runner=None):
        self.model, self.params, self.theta0, self.sigma = model, list(params), theta0.copy(), sigma
        self.effects, self.starts, self.seed, self.threshold, self.progress = effects, starts, seed, threshold, progress
        self.runner = runner or LocalJobs()

    def fit(self, experiments) -> "EffectSelection":
        # the fits' linear algebra is small (samples × a few parameters): BLAS threads there only
        # contend with the candidate threads (52 s of CPU for the seal where 19 s do the same work)
        from threadpoolctl import threadpool_limits
        with threadpool_limits(1):
            return self._fit(experiments)

    def _fit(self, experiments) -> "EffectSelection":
        self.experiments = experiments
        res = Residuals(self.model, experiments, self.params, self.theta0.copy(), self.sigma)
        base = fit(res, starts=self.starts, seed=self.seed)
        n_eff = n_effective(base.segments)
        base.with_n_eff(n_eff)
        self.before_ = self.after_ = base
        self.theta_before_ = self.theta_after_ = res.theta(base.values)
        self.bic_before_, self.n_eff_before_ = bic(base.rss, base.n, n_eff, len(self.params)), n_eff
        self.selected_, self.trials_ = [], []
        self._without_records = {}
        self._first = {p.name: p.start for p in self.params}   # declared (or small-effect) starts
        current_res, current_bic = res, self.bic_before_
        self.white_after_ = None
        for rnd in range(1, 20):
            if white_at_noise(self.after_.segments):
                self.white_after_ = rnd - 1     # rounds it took: nothing is left for an effect to explain
                break
            pool = [c for c in candidates(self.model, self.theta_after_) if _wanted(c, self.effects)]
            if not pool:
                break
            trials = self._try_all([self._try(c, current_res, n_eff, current_bic, rnd) for c in pool])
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
                duos = itertools.combinations(sorted(usable, key=lambda tr: tr[0].bic)[:3], 2)
                pairs = self._try_all([self._try_pair(a[0], b[0], current_res, n_eff, current_bic, rnd)
                                       for a, b in duos])
                self.trials_ += [t for t, _ in pairs]
                pairs = [(t, r) for t, r in pairs if not t.at_bound and t.delta_bic < -self.threshold]
                if not pairs:
                    break
                best, best_res = min(pairs, key=lambda tr: tr[0].bic)
            best, best_res = self._predicts(best, best_res, usable, current_res)
            if best is None:   # it only fits the data it was fitted on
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
        self.term_ = None
        if self.effects != "none" and structured(self.after_.segments):
            self._sparse(current_res, n_eff, current_bic, rnd)
        return self

    def _job(self, cands, extra, current_res, n_eff, current_bic, rnd, scan) -> "Job":
        """The refit with `cands` switched on, as plain values (a Dask worker runs it as well)."""
        th = self.theta_after_.copy()
        for c in cands:
            th[self.model.layout.param_index[c.switch]] = 1.0
        base = tuple(with_values(current_res, self.after_.values))
        return Job(tuple(cands), base, tuple(extra), th, tuple(self._declared(base)),
                   self.sigma, self.seed, n_eff, current_bic, rnd, scan)

    def _declared(self, params) -> list[float]:
        """The declared (or, for an effect taken, its small-effect) start of each parameter: where a
        refit also starts, since the current fit may have bent a parameter to mimic what is missing."""
        return [self._first.get(p.name, p.start) for p in params]

    def _try_all(self, jobs: list["Job"]) -> list:
        """(Trial, its Residuals) of every job, on this machine's threads or on the cluster."""
        finished = itertools.count(1)   # next() is atomic: the jobs finish on several threads

        def done(_, trial):
            k = next(finished)
            if self.progress:
                names = [c.effect for c in (trial.candidate, trial.partner) if c is not None]
                self.progress(f"round {trial.round} ({k}/{len(jobs)} done): " +
                              (" with ".join(names) if trial.partner else f"{trial.candidate.component}.{names[0]}"))
        trials = self.runner.map(self.model, self.experiments, jobs, done)
        return [(t, j.residuals(self.model, self.experiments)) for t, j in zip(trials, jobs)]

    def _try(self, c: Candidate, current_res, n_eff, current_bic, rnd) -> "Job":
        """A refit with candidate c switched on, from the best point of two scans over c's
        parameters (run_job)."""
        return self._job([c], c.params, current_res, n_eff, current_bic, rnd, scan=True)

    def _try_pair(self, a: Trial, b: Trial, current_res, n_eff, current_bic, rnd) -> "Job":
        """A refit with two candidates on, from each one's own fitted values (no scan: their singles
        already found their basins)."""
        n = len(current_res.params)
        extra = [FitParam(p.name, p.quantity, p.lo, p.hi, float(v)) for p, v in
                 zip(a.candidate.params + b.candidate.params,
                     list(a.result.values[n:]) + list(b.result.values[n:]))]
        return self._job([a.candidate, b.candidate], extra, current_res, n_eff, current_bic, rnd, scan=False)

    def _held_out(self, best: Trial, res, current_res) -> tuple[float, float]:
        """(RSS without, RSS with the effect) on the held-out time blocks, each model refitted on
        the other blocks from its fit on all the data."""
        def held_out_rss(rv):
            r, values = rv
            params = with_values(r, values)
            half = Residuals(r.model, self.experiments, params, r.theta0, self.sigma, rows="fit")
            got = fit(half, starts=1, seed=self.seed)
            test = Residuals(r.model, self.experiments, params, r.theta0, self.sigma, rows="test")
            v = test.vector(test.predictions(got.values))
            return float(v @ v)
        out = _each(held_out_rss, [(current_res, self.after_.values), (res, best.result.values)],
                    self.runner.workers)
        return out[0], out[1]

    def _predicts(self, best: Trial, best_res, usable, current_res):
        """The effect to take, or (None, None). It must lower the error on data it was not fitted
        on: the held-out time blocks and, with three records or more, each record predicted from
        the others (leave one record out: an effect that only fits the records it saw does not
        describe the process at another operating point). With one or two records that is the
        leader in BIC if it passes; with three or more, of the leader and the next two singles that
        pay in BIC, the one that predicts the left-out records best (a power law in the pressure
        against the linear one: BIC weighs the records it has, the rule the ones it has not)."""
        order = [best] + [t for t, _ in sorted(usable, key=lambda tr: tr[0].bic)
                          if t is not best and t.partner is None and t.delta_bic < -self.threshold][:2]
        by_trial = {id(t): r for t, r in usable}
        by_trial[id(best)] = best_res
        passed = []
        for trial in order:
            res = by_trial[id(trial)]
            trial.held_out = self._held_out(trial, res, current_res)
            if trial.held_out[1] >= trial.held_out[0]:
                continue
            if len(self.experiments) < 3:
                return trial, res
            trial.held_out_records = self._held_out_records(trial, res, current_res)
            if predicts_records(trial.held_out_records):
                passed.append((sum(w for _, w in trial.held_out_records.values()), trial, res))
        if not passed:
            return None, None
        _, trial, res = min(passed, key=lambda x: x[0])
        return trial, res

    def _held_out_records(self, trial: Trial, res, current_res) -> dict:
        """{record: (RSS without, RSS with the effect)} on each record, both models refitted on the
        other records from their fits on all of them."""
        exps = self.experiments

        def predicted(job):
            (r, values), k = job
            params = with_values(r, values)
            rest = Residuals(r.model, [x for j, x in enumerate(exps) if j != k], params, r.theta0, self.sigma)
            got = fit(rest, starts=1, seed=self.seed)
            test = Residuals(r.model, [exps[k]], params, r.theta0, self.sigma)
            v = test.vector(test.predictions(got.values))
            return float(v @ v)
        key = id(current_res)   # the model without it is the same for every candidate of a round
        if self._without_records.get("key") != key:
            base = _each(predicted, [((current_res, self.after_.values), k) for k in range(len(exps))],
                         self.runner.workers)
            self._without_records = {"key": key, "rss": base}
        with_ = _each(predicted, [((res, trial.result.values), k) for k in range(len(exps))], self.runner.workers)
        return {exps[k].name: (self._without_records["rss"][k], with_[k]) for k in range(len(exps))}

    def _polish(self, best: Trial, res, n_eff, current_bic) -> None:
        """Refit the leader also from the declared values: the current fit may have bent a
        parameter to mimic the missing effect (a static friction absorbing entrained air, say)."""
        k = len(best.candidate.params)
        declared = self._declared(res.params)
        mixed = declared[:len(declared) - k] + list(best.result.values[len(declared) - k:])
        polished = fit(res, starts=1, seed=self.seed, n_eff=n_eff, also_from=[declared, mixed])
        if polished.rss < best.result.rss:
            best.result = polished
            best.bic = bic(polished.rss, polished.n, n_eff, len(res.params))
            best.delta_bic = best.bic - current_bic
            best.at_bound = at_bound(polished, len(declared) - k)   # judged on what it now is


    def _sparse(self, current_res, n_eff, current_bic, rnd) -> None:
        """When the catalogue runs out and the residual is still structured: a sparse sum of a
        component's dictionary of shapes (an effect with `sparse`, e.g. the cylinder's
        friction_terms). Each coefficient's effect on the weighted residual is measured once (one
        batch); the best subsets of at most MAX_TERMS by the BIC of that linear problem are refitted
        with the simulation in the loop (those it cannot tell apart, below), and the one taken is
        judged by the same BIC, bound and held-out rules as a catalogue effect. The model gains the
        term's code only here (compile_circuit's emit)."""
        from ..compiler import compile_circuit
        sums = []
        for comp in self.model.spec.components.values():
            for eff in (e for e in comp.effects if e.sparse and _wanted(Candidate(comp.name, comp.type, e.name, ()),
                                                                          self.effects)):
                switch = f"{comp.name}.{eff.name}.on"
                if self.theta_after_[self.model.layout.param_index[switch]] > 0.5:
                    continue
                model = compile_circuit(self.model.spec, emit=frozenset({f"{comp.name}.{eff.name}"}))
                th = self.theta_after_.copy()
                th[model.layout.param_index[switch]] = 1.0
                base = with_values(current_res, self.after_.values)
                size = comp.term_scale(eff.name)
                terms = [FitParam(f"{comp.name}.{eff.name}.{p.name}", p.quantity, -1e3 * size, 1e3 * size, 0.0)
                         for p in eff.params]
                for subset, lin_bic, coef in _best_subsets(Residuals(model, self.experiments, base + terms, th,
                                                                     self.sigma),
                                                           [p.start for p in base], size, n_eff, current_bic, len(base)):
                    chosen = [FitParam(terms[i].name, terms[i].quantity, terms[i].lo, terms[i].hi,
                                       float(np.clip(c, terms[i].lo, terms[i].hi))) for i, c in zip(subset, coef)]
                    sums.append((lin_bic, comp, eff, model, th, base, chosen))
        if not sums:
            return
        # the linear problem ranks the sums; where it cannot tell the best few apart (ΔBIC within
        # RIVAL) they are refitted with the simulation, which overrides the linear ranking only where
        # it tells them apart by more than RIVAL: a large missing flow (a notch adding a third to a
        # return edge) is far from linear, its three best sums spanned 1.2 in linear BIC, and the
        # first of them, refitted, left p1 at 6 times the noise where the third reached it. Sums the
        # refits cannot tell apart either are reported beside the one taken (a seat leak and a
        # bypass of the CBV: the same flow wherever the valve is shut)
        ranked = sorted(sums, key=lambda x: x[0])
        best = [x for x in ranked if x[0] - ranked[0][0] < RIVAL][:SUMS]
        refits = _each(lambda x: self._refit_sum(*x[3:], n_eff), best, self.runner.workers)
        sums_ = [self._sum_trial(x, refit, current_bic, n_eff, rnd) for x, refit in zip(best, refits)]
        k = 0 if min(t.bic for t in sums_) > sums_[0].bic - RIVAL else min(range(len(sums_)), key=lambda i: sums_[i].bic)
        trial = sums_[k]
        (r, res, chosen), (_, comp, eff, model, th, base, _) = refits[k], best[k]
        cand = trial.candidate
        seen = {tuple(p.name for p in cand.params)}
        for t in sums_:
            shapes = tuple(p.name for p in t.candidate.params)
            if shapes not in seen and abs(t.bic - trial.bic) < RIVAL:
                seen.add(shapes)
                trial.rivals.append(t)
        trial.at_bound = at_bound(r, len(base)) or self._implausible(comp, eff, model, res.theta(r.values))
        trial.sparse = True
        trial.before = (self.after_.preds, self.theta_after_.copy(), res.theta(r.values))   # for its figure
        self.trials_.append(trial)
        if self.progress:
            self.progress(f"outside the catalogue: {comp.name}.{eff.name}")
        if trial.at_bound or trial.delta_bic >= -self.threshold:
            return
        trial.held_out = self._held_out(trial, res, current_res)
        if trial.held_out[1] >= trial.held_out[0]:
            return
        if len(self.experiments) >= 3:   # and the records left out, each from the others
            trial.held_out_records = self._held_out_records(trial, res, current_res)
            if not predicts_records(trial.held_out_records):
                return
        trial.accepted = True
        trial.inclusion = inclusion_probability(self.after_.segments, r.segments, n_eff, len(chosen),
                                                self.threshold, self.seed)
        self.selected_.append(cand)
        self.model, self.after_, self.theta_after_ = model, r, res.theta(r.values)
        self.term_ = trial
        self._drop_stand_ins(res, n_eff)

    def _drop_stand_ins(self, res, n_eff) -> None:
        """Backward steps once a sum of shapes is taken: a catalogue effect taken in an earlier round
        may only have stood in for part of what the sum now explains (the independent crane at
        ψ = 5 with a notched return edge had kept a deadband of 4e-7 and a flow force of
        0.005 ± 0.005 beside the notch). Each is refitted away; the one whose going costs the least
        BIC goes if that is less than the threshold, and again, until none may go."""
        while True:
            taken = [c for c in self.selected_ if c is not self.term_.candidate]
            if not taken:
                return
            current = bic(self.after_.rss, self.after_.n, n_eff, len(res.params))
            outs = _each(lambda c: self._without(c, res, n_eff), taken, self.runner.workers)
            k = min(range(len(taken)), key=lambda i: outs[i][0])
            if outs[k][0] - current >= self.threshold:
                return
            _, r, res = outs[k]
            self.selected_.remove(taken[k])
            next(t for t in self.trials_ if t.accepted and taken[k] in (t.candidate, t.partner)).dropped = True
            self.after_, self.theta_after_ = r, res.theta(r.values)
            self.term_.result = r     # the sum's coefficients as refitted without it

    def _without(self, c: Candidate, res, n_eff):
        """(BIC, FitResult, Residuals) of the current model with candidate c switched off again."""
        mine = f"{c.component}.{c.effect}."
        th = res.theta(self.after_.values)
        th[self.model.layout.param_index[c.switch]] = 0.0
        kept = [p for p in with_values(res, self.after_.values) if not p.name.startswith(mine)]
        less = Residuals(self.model, self.experiments, kept, th, self.sigma)
        r = fit(less, starts=1, seed=self.seed, n_eff=n_eff)
        return bic(r.rss, r.n, n_eff, len(kept)), r, less

    def _sum_trial(self, ranked, refit, current_bic, n_eff, rnd) -> Trial:
        """The Trial of one refitted sum of shapes (`ranked`: its entry of _sparse's ranking)."""
        r, res, chosen = refit
        _, comp, eff = ranked[:3]
        b = bic(r.rss, r.n, n_eff, len(res.params))
        return Trial(Candidate(comp.name, comp.type, eff.name, tuple(chosen), eff.reveal), r, b, b - current_bic,
                     rnd + 1)

    def _refit_sum(self, model, th, base, chosen, n_eff):
        """(FitResult, Residuals, shapes) of a sum of dictionary shapes refitted with the simulation
        in the loop, without the shapes the refit shrinks to nothing."""
        declared = self._declared(base)
        while True:
            res = Residuals(model, self.experiments, base + chosen, th, self.sigma)
            # from the linear solution, from zero (the model as it stands), and from the linear
            # solution with the others at their declared values (the current fit may have bent β
            # to mimic the missing flow; from there a notch of 24 l/min came out 1 % short, with a
            # spurious 0.7 l/min on another edge and p1 at 1.4 times the noise)
            linear = better_start(res, [[p.start for p in base + chosen], declared + [p.start for p in chosen]])
            r = fit(res, starts=0, seed=self.seed, n_eff=n_eff, loss="linear",
                    also_from=[linear, [p.start for p in base] + [0.0] * len(chosen)])
            kept = _weighty(chosen, r.values[len(base):])
            if len(kept) == len(chosen):
                return r, res, chosen
            chosen = kept    # a shape the refit shrank to nothing says nothing: refitted without it

    def _implausible(self, comp, eff, model, th) -> str:
        """The component's own judgement of a fitted effect on the first record ("" if physical)."""
        from .compare import predict
        sol = predict(model, self.experiments[0], th)[1]
        if sol is None:
            return "its simulation fails"
        lay = model.layout
        return comp.implausible(eff.name, lambda n: float(th[lay.param_index[f"{comp.name}.{eff.name}.{n}"]]), sol)


STRUCTURED = 0.5   # lag-1 autocorrelation above which a signal's residual is still structured
# A residual that is white (|lag-1| within WHITE standard errors 1/√n of a white series) at the
# sensor's noise (RMS within AT_NOISE σ) holds nothing a physical effect could explain, only noise
# an extra parameter would fit: the rounds stop there. On the crane with one missing effect this
# skips the confirming round that cost 40 % of the calibration. A fixed lag-1 of 0.1 was too
# lax: 2 % air in the loaded cylinder, absorbed by the declared fit, left lag-1 0.083 over 2 000
# samples (3.7 standard errors) and was not looked for.
WHITE, AT_NOISE = 3.0, 1.1


def predicts_records(by_record: dict) -> bool:
    """Leave one record out: an effect predicts the records it was not fitted on if it lowers the
    error on more than half of them and in total. The total alone is not enough: with three records
    a law bent to the one that differs (the O-ring's 3 bar record, 0.8 N off the line through the
    others) lowers the sum while the two others stay as they were (it then took 3.2 N on the 7 bar
    record it did not see, where the hand fit gives 2.1). A record counts as better predicted when
    its error falls by more than RECORD_GAIN."""
    better = sum(1 for wo, w in by_record.values() if w < (1.0 - RECORD_GAIN) * wo)
    return better > len(by_record) / 2 and sum(w for _, w in by_record.values()) < sum(wo for wo, _ in by_record.values())


def white_at_noise(segments) -> bool:
    """Every record's every weighted residual (model − data)/σ is white noise of about unit RMS."""
    return all(abs(lag1(r)) < WHITE / math.sqrt(r.size) and float(np.sqrt(np.mean(r * r))) < AT_NOISE
               for _, _, r in segments if r.size > 10)


def structured(segments) -> bool:
    """Some signal's residual in some record is not white: what a missing law leaves."""
    return any(lag1(r) > STRUCTURED for _, _, r in segments if r.size > 10)


MAX_TERMS = 3      # shapes in a sparse sum at most: more would be a curve fit, not an explanation
SUMS = 3           # at most this many sums the linear problem cannot tell apart are refitted
COLLINEAR = 100.0  # condition number of a subset's unit columns above which its shapes are one


def _best_subsets(res, current, size, n_eff, current_bic, n_base) -> list:
    """[(indices, BIC, coefficients)] of the SUMS best subsets of at most MAX_TERMS dictionary shapes
    for the linearised problem r + J c ≈ 0 that lower the BIC, best first; J measured by one batch
    of simulations at coefficient `size`·1e-2. Exhaustive: ten shapes give 175 subsets of small
    least squares."""
    k = len(res.params) - n_base
    step = 1e-2 * size
    points = [list(current) + [0.0] * k] + [list(current) + [step if j == i else 0.0 for j in range(k)]
                                              for i in range(k)]
    cols = res.batch(points)
    r0 = cols[0]
    jac = np.column_stack([(c - r0) / step for c in cols[1:]])
    usable = [i for i in range(k) if np.all(np.isfinite(jac[:, i])) and np.any(jac[:, i] != 0)]
    found = []
    for m in range(1, MAX_TERMS + 1):
        for subset in itertools.combinations(usable, m):
            a = jac[:, subset]
            # shapes the data cannot tell apart (sat(v) and |sat(v)| on a one-way stroke) would fit
            # as a huge pair that cancels: such a subset explains nothing
            if m > 1 and np.linalg.cond(a / np.linalg.norm(a, axis=0)) > COLLINEAR:
                continue
            c, *_ = np.linalg.lstsq(a, -r0, rcond=None)
            rss = float(np.sum((r0 + a @ c) ** 2))
            b = bic(rss, r0.size, n_eff, n_base + m)
            if b < current_bic:
                found.append((subset, b, c))
    return sorted(found, key=lambda x: x[1])[:SUMS]


NEGLIGIBLE = 0.01   # a dictionary shape below this share of the sum's largest, at their common scale


def _weighty(chosen: list[FitParam], values) -> list[FitParam]:
    """The shapes of a fitted sum that matter, starting at their fitted values: every coefficient is
    the shape's size at the dictionary's common scale (N at 0.1 m/s and 100 bar, m³/s at 100 bar),
    so one below 1 % of the largest is a rounding of the fit, not a finding (a seat leak of
    0.0003 l/min beside a 40 l/min gain; a verdict would name it)."""
    top = max((abs(float(v)) for v in values), default=0.0)
    return [FitParam(p.name, p.quantity, p.lo, p.hi, float(v)) for p, v in zip(chosen, values)
            if abs(float(v)) >= NEGLIGIBLE * top]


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


def _each(fn, items: list, workers: int | None = None) -> list:
    """fn over items on one thread per core (or `workers`), results in order."""
    import os
    from ..csolver import map_threads
    return map_threads(fn, items, workers or os.cpu_count() or 1, pool="fits")


def _wanted(c: Candidate, effects) -> bool:
    if effects == "auto":
        return True
    if effects == "none":
        return False
    return f"{c.component}.{c.effect}" in effects or c.effect in effects
