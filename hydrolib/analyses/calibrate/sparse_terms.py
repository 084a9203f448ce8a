"""The sparse stage: when the catalogue runs out, a sum of a component's dictionary shapes fitted to
the residual (best subsets by a linear problem, the few it cannot tell apart refitted with the
simulation), and the backward steps once it is taken. EffectSelection takes it from SparseStage."""
from __future__ import annotations

import itertools

import numpy as np

from ...component import Run, hook
# A component's hooks for its sparse effects (optional): term_scale(effect), the size [SI] of the
# coefficients (their range and the step that measures each shape); implausible(effect, value, sol),
# why a fitted sum is not physical on this run ("" if it is: the fit is then refused as at a bound);
# term_curve(effect, value, sol) draws it (figures.py)
from .candidates import RIVAL, Candidate, Trial, _wanted, at_bound, bic, with_values
from .residual_tests import inclusion_probability
from .fit import FitParam, Residuals, fit
from .jobs import _each, better_start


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


class SparseStage:
    """A sum of dictionary shapes where the catalogue runs out (a mixin of EffectSelection)."""

    def _sparse(self, current_res, n_eff, current_bic, rnd) -> None:
        """When the catalogue runs out and the residual is still structured: a sparse sum of a
        component's dictionary of shapes (an effect with `sparse`, e.g. the cylinder's
        friction_terms). Each coefficient's effect on the weighted residual is measured once (one
        batch); the best subsets of at most MAX_TERMS by the BIC of that linear problem are refitted
        with the simulation in the loop (those it cannot tell apart, below), and the one taken is
        judged by the same BIC, bound and held-out rules as a catalogue effect. The model gains the
        term's code only here (compile_circuit's emit)."""
        from ...compile.compiler import compile_circuit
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
                size = hook(comp, "term_scale", lambda effect: 1.0)(eff.name)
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
        refits, out = self._refits(best, n_eff)
        if all(out) and len(best[0][6]) > 1:
            # every sum is out: the first without the shape that made it unphysical (a breakaway of
            # -98 kN below 1 mm/s beside the drag it was fitted with), refitted; a shape is that one
            # if its fitted sum without it is physical (one simulation each, where a refit is many)
            x, (r0, res0, _) = best[0], refits[0]
            th0, lay = res0.theta(r0.values), x[3].layout
            fewer = []
            for q in x[6]:
                th_q = th0.copy()
                th_q[lay.param_index[q.name]] = 0.0
                if not self._implausible(x[1], x[2], x[3], th_q):
                    fewer.append((*x[:6], [p for p in x[6] if p is not q]))
            if fewer:
                more, out_more = self._refits(fewer, n_eff)
                best, refits, out = best + fewer, refits + more, out + out_more
        sums_ = [self._sum_trial(x, refit, current_bic, n_eff, rnd) for x, refit in zip(best, refits)]
        # a sum at a bound or unphysical on this run (a friction pushing along the motion) is out,
        # and the next one is judged; where all are, the first is reported as refused
        keep = [i for i in range(len(sums_)) if not out[i]] or [0]
        first = keep[0]
        k = first if min(sums_[i].bic for i in keep) > sums_[first].bic - RIVAL else \
            min(keep, key=lambda i: sums_[i].bic)
        trial = sums_[k]
        (r, res, chosen), (_, comp, eff, model, th, base, _) = refits[k], best[k]
        cand = trial.candidate
        seen = {tuple(p.name for p in cand.params)}
        for i, t in enumerate(sums_):
            shapes = tuple(p.name for p in t.candidate.params)
            if shapes not in seen and not out[i] and abs(t.bic - trial.bic) < RIVAL:
                seen.add(shapes)
                trial.rivals.append(t)
        trial.at_bound = out[k]
        trial.sparse = True
        trial.before = (self.after_.preds, self.theta_after_.copy(), res.theta(r.values))   # for its figure
        self.trials_.append(trial)
        if self.progress:
            self.progress(f"outside the catalogue: {comp.name}.{eff.name}")
        if trial.at_bound or trial.delta_bic >= -self.threshold:
            return
        if not self._predicts_unseen(trial, res, current_res):   # time blocks, and records left out
            return
        trial.accepted = True
        trial.inclusion = inclusion_probability(self.after_.segments, r.segments, n_eff, len(chosen),
                                                self.threshold, self.seed)
        self.selected_.append(cand)
        self.model, self.after_, self.theta_after_ = model, r, res.theta(r.values)
        self.term_ = trial
        self._drop_stand_ins(res, n_eff)

    def _refits(self, sums, n_eff) -> tuple[list, list]:
        """Each sum refitted with the simulation, and why each is out ("" where it is not): at a
        bound, or unphysical on this run (the component's `implausible`)."""
        refits = _each(lambda x: self._refit_sum(*x[3:], n_eff), sums, self.runner.workers)
        out = [at_bound(r, len(x[5])) or self._implausible(x[1], x[2], x[3], res.theta(r.values))
               for x, (r, res, _) in zip(sums, refits)]
        return refits, out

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
            # the two starts on threads of their own (the first best is kept: the serial result);
            # the seal's stage refits one or two sums, which left a core idle: 5.4-5.7 -> 4.7-5.0 s
            r = fit(res, starts=0, seed=self.seed, n_eff=n_eff, loss="linear", parallel=True,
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
        value = lambda n: float(th[lay.param_index[f"{comp.name}.{eff.name}.{n}"]])  # noqa: E731
        return hook(comp, "implausible", lambda effect, value, run: "")(eff.name, value, Run.of(sol))
