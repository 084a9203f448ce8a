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

The parts, one file each: candidates.py (what is tried, a refit's record, the scans), jobs.py (a
refit as plain values, on threads or a cluster), heldout.py (data an effect was not fitted on:
time blocks, records left out), sparse_terms.py (a sum of shapes when the catalogue runs out),
residual_tests.py (white at the noise, still structured, the bootstrap); this file the rounds.
"""
from __future__ import annotations

import itertools
import time

from .candidates import RIVAL, THRESHOLD, Candidate, Trial, _wanted, at_bound, bic, candidates, inert, with_values
from .residual_tests import inclusion_probability, structured, white_at_noise
from .fit import FitParam, Residuals, fit
from .heldout import HeldOutChecks
from .jobs import Job, LocalJobs
from .residual import n_effective
from .sparse_terms import SparseStage


class EffectSelection(HeldOutChecks, SparseStage):
    """Fit the declared model, then add catalogue effects while the BIC says they are worth it.

    Configuration in the constructor, work in `fit(experiments)`, results with a trailing
    underscore: before_/after_ (FitResult), theta_before_/theta_after_, selected_ (Candidates),
    trials_ (every refit, all rounds), bic_before_, n_eff_before_, white_after_ (the rounds after
    which every residual was white at the noise, None if they ended otherwise), inert_ (the
    candidates that move no compared output on these data: not tried).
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
        clock = time.perf_counter()
        res = Residuals(self.model, experiments, self.params, self.theta0.copy(), self.sigma)
        base = fit(res, starts=self.starts, seed=self.seed, parallel=True)
        self.timings_ = {"declared fit": time.perf_counter() - clock}   # phase -> seconds, for the user
        n_eff = n_effective(base.segments)
        base.with_n_eff(n_eff)
        self.before_ = self.after_ = base
        self.theta_before_ = self.theta_after_ = res.theta(base.values)
        self.bic_before_, self.n_eff_before_ = bic(base.rss, base.n, n_eff, len(self.params)), n_eff
        self.selected_, self.trials_ = [], []
        self._without_records, self._without_blocks = {}, {}
        self._first = {p.name: p.start for p in self.params}   # declared (or small-effect) starts
        current_res, current_bic = res, self.bic_before_
        self.white_after_ = None
        floors = {(k, n): f / self.sigma[n] for k, exp in enumerate(experiments)
                  for n, f in exp.input_floor.items() if n in self.sigma}
        # effects that cannot act on these data are named, not tried (the circuit's structure, not a
        # round's fit, makes them inert: probed once)
        self.inert_ = inert(res, base.values, [c for c in candidates(self.model, self.theta_after_)
                                               if _wanted(c, self.effects)])
        skip = {c.switch for c in self.inert_}
        marks = []
        for rnd in range(1, 20):
            marks.append((rnd, time.perf_counter()))
            if white_at_noise(self.after_.segments, floors):
                self.white_after_ = rnd - 1     # rounds it took: nothing is left for an effect to explain
                break
            pool = [c for c in candidates(self.model, self.theta_after_)
                    if _wanted(c, self.effects) and c.switch not in skip]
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
        marks.append((None, time.perf_counter()))
        self.timings_.update({f"round {r}": b - a for (r, a), (_, b) in zip(marks, marks[1:])})
        self.term_ = None
        if self.effects != "none" and structured(self.after_.segments):
            clock = time.perf_counter()
            self._sparse(current_res, n_eff, current_bic, rnd)
            self.timings_["sparse stage"] = time.perf_counter() - clock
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

    def _polish(self, best: Trial, res, n_eff, current_bic) -> None:
        """Refit the leader also from the declared values: the current fit may have bent a
        parameter to mimic the missing effect (a static friction absorbing entrained air, say)."""
        k = len(best.candidate.params)
        declared = self._declared(res.params)
        mixed = declared[:len(declared) - k] + list(best.result.values[len(declared) - k:])
        polished = fit(res, starts=1, seed=self.seed, n_eff=n_eff, also_from=[declared, mixed], parallel=True)
        if polished.rss < best.result.rss:
            best.result = polished
            best.bic = bic(polished.rss, polished.n, n_eff, len(res.params))
            best.delta_bic = best.bic - current_bic
            best.at_bound = at_bound(polished, len(declared) - k)   # judged on what it now is
