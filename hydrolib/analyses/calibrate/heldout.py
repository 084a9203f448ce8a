"""Data an effect was not fitted on: the held-out time blocks of every record and, with three
records or more, each record predicted from the others (leave one record out). EffectSelection
takes these checks from HeldOutChecks."""
from __future__ import annotations

from .candidates import Trial, with_values
from .fit import Residuals, fit
from .jobs import _each

RECORD_GAIN = 0.01   # (chosen) a left-out record is better predicted when its RSS falls by more than 1 %


def predicts_records(by_record: dict) -> bool:
    """Leave one record out: an effect predicts the records it was not fitted on if it lowers the
    error on more than half of them and in total. The total alone is not enough: with three records
    a law bent to the one that differs (the O-ring's 3 bar record, 0.8 N off the line through the
    others) lowers the sum while the two others stay as they were (it then took 3.2 N on the 7 bar
    record it did not see, where the hand fit gives 2.1). A record counts as better predicted when
    its error falls by more than RECORD_GAIN."""
    better = sum(1 for wo, w in by_record.values() if w < (1.0 - RECORD_GAIN) * wo)
    return better > len(by_record) / 2 and sum(w for _, w in by_record.values()) < sum(wo for wo, _ in by_record.values())


class HeldOutChecks:
    """The selection's checks on data an effect was not fitted on (a mixin of EffectSelection)."""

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
            if not self._predicts_unseen(trial, res, current_res):
                continue
            if len(self.experiments) < 3:
                return trial, res
            passed.append((sum(w for _, w in trial.held_out_records.values()), trial, res))
        if not passed:
            return None, None
        _, trial, res = min(passed, key=lambda x: x[0])
        return trial, res

    def _predicts_unseen(self, trial: Trial, res, current_res) -> bool:
        """Whether the trial lowers the error on the held-out time blocks and, with three records
        or more, on the records left out (predicts_records); both checks are kept on the trial."""
        trial.held_out = self._held_out(trial, res, current_res)
        if trial.held_out[1] >= trial.held_out[0]:
            return False
        if len(self.experiments) >= 3:
            trial.held_out_records, trial.held_out_stalled = self._held_out_records(trial, res, current_res)
            return predicts_records(trial.held_out_records)
        return True

    def _round_key(self, current_res) -> tuple:
        """The model without the candidate is the same for every candidate of a round: its fit's
        parameters and values name it (an id alone could be a freed round's, reused)."""
        return tuple(p.name for p in current_res.params), self.after_.values.tobytes()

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
        key = self._round_key(current_res)
        if self._without_blocks.get("key") == key:
            return self._without_blocks["rss"], held_out_rss((res, best.result.values))
        out = _each(held_out_rss, [(current_res, self.after_.values), (res, best.result.values)],
                    self.runner.workers)
        self._without_blocks = {"key": key, "rss": out[0]}
        return out[0], out[1]

    def _held_out_records(self, trial: Trial, res, current_res) -> tuple[dict, list]:
        """({record: (RSS without, RSS with the effect)} on each record, both models refitted on the
        other records from their fits on all of them; the records where either refit stopped at its
        evaluation limit before converging)."""
        exps = self.experiments

        def predicted(job):
            (r, values), k = job
            params = with_values(r, values)
            rest = Residuals(r.model, [x for j, x in enumerate(exps) if j != k], params, r.theta0, self.sigma)
            got = fit(rest, starts=1, seed=self.seed)
            test = Residuals(r.model, [exps[k]], params, r.theta0, self.sigma)
            v = test.vector(test.predictions(got.values))
            return float(v @ v), got.success
        key = self._round_key(current_res)
        mine = [((res, trial.result.values), k) for k in range(len(exps))]
        if self._without_records.get("key") != key:   # both models' refits in one go: fewer idle cores
            both = _each(predicted, [((current_res, self.after_.values), k) for k in range(len(exps))] + mine,
                         self.runner.workers)
            self._without_records = {"key": key, "refits": both[:len(exps)]}   # (RSS, converged) a record
            with_ = both[len(exps):]
        else:
            with_ = _each(predicted, mine, self.runner.workers)
        without = self._without_records["refits"]
        return ({exps[k].name: (without[k][0], with_[k][0]) for k in range(len(exps))},
                [exps[k].name for k in range(len(exps)) if not (without[k][1] and with_[k][1])])
