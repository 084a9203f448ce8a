"""A candidate's refit as plain values (Job), run here on threads (LocalJobs) or on a cluster
(remote.py): the scans, then one local fit."""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from .candidates import SCAN_OPTIONS, Candidate, Trial, at_bound, bic, scan
from .fit import FitParam, Residuals, fit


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
    """Jobs on this machine: two threads a core (or `workers`). The simulations inside run in C
    and let go of the GIL, so candidate fits overlap (each is deterministic: the order cannot
    matter). Two a core, since a fit waits on one simulation at a time between its Jacobian's
    batches, which left a core idle: the independent crane's calibration 0.90 and the
    three-record seal's 0.93 of the wall time with one a core (alternating runs, 5-6 of each)."""

    def __init__(self, workers: int | None = None):
        self.workers = workers

    def close(self) -> None:
        """Nothing to release: the threads are kept for the next calibration."""

    def map(self, model, experiments, jobs, done) -> list[Trial]:
        def one(ij):
            trial = run_job(model, experiments, ij[1])
            done(ij[0], trial)
            return trial
        return _each(one, list(enumerate(jobs)), self.workers)


def _each(fn, items: list, workers: int | None = None) -> list:
    """fn over items on two threads a core (or `workers`, LocalJobs), results in order."""
    from ...compile.csolver import map_threads
    return map_threads(fn, items, workers or 2 * (os.cpu_count() or 1), pool="fits")
