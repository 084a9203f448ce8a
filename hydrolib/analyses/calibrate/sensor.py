"""The measurement chain as a place for the residual (issue 28): a sensor that reads each record
with an offset of its own.

A force or pressure sensor zeroed before each run reads every record a little off; in real data
that is the most common "effect", and it is not physics: no catalogue effect may be fitted to it.
Before the effect selection, for each output measured in two or more records:
1. The declared model is fitted with an offset b_k per record (variable projection: for given
   parameters a record's least-squares offset is the mean of its residual, so the offsets add no
   dimension to the search) and without.
2. An offset per record is told from the physics only where no fitted parameter can make one: a
   parameter whose sensitivity is (nearly) constant within each record (a piston area at a
   record's constant pressure) moves a record's level exactly as an offset does. Then the offsets
   are not fitted, and the report names that parameter and what would separate the two.
3. They are taken where they lower the BIC by the selection's threshold (one parameter per
   record) and do not follow the operating point: a level that grows with a record's mean
   pressure (an input's mean, fitted by a line through the records explains FOLLOWS of the
   offsets' spread) is a force the model lacks, not a sensor. Two records at different operating
   points always lie on a line, so two such records cannot show a sensor offset; repeated runs at
   one operating point can.
4. Taken offsets are subtracted from the measurements, so the selection and every later fit see a
   zeroed sensor; `sensor` in calibration.json and the verdict say so ("the force sensor of F
   reads +0.83 N in oring_3bar").
A gain per record is not proposed: it is a scale of the output, which every load or area
parameter makes as well.

`hydro compare` (standstill below) predicts a new record both ways: with the sensor as zeroed
(offset 0) and with the offset read where the record starts at rest, where there is such a stretch.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ...compile.model import signal_quantity
from ...units import si_factor
from .candidates import bic
from .fit import FAILED, Residuals, fit, noise_level
from .residual import n_effective

# a parameter is confounded with the offsets when all but this share of its sensitivity is a
# level per record (chosen: the piston diameter of the seal bench at constant pressure leaves
# 0.1 %, the friction velocity 60 %; 5 % keeps a parameter that the records' own variation pins)
CONFOUNDED = 0.05
# the rest a record must start with for its offset to be read there (chosen: 5 samples and 50 ms,
# so that the offset's own noise is below half the sensor's)
MIN_REST_ROWS, MIN_REST_S = 5, 0.05
REST_NOISE = 5.0   # an input has moved once it leaves its first value by this many of its noise σ
# the last stretch before the inputs move is not rest for the model: an input differentiated from
# another (v from s, data.derivative's 0.1 s window) already sees the motion coming
REST_MARGIN_S = 0.1
# offsets that a line in one input's record means explains to this share of their variance follow
# the operating point (chosen: three records of random offsets pass a 0.9 line by chance 1 in 7)
FOLLOWS = 0.9
SAME_POINT = 0.01  # records whose means of an input differ by less than this share of its scale: one point


class OffsetResiduals(Residuals):
    """Residuals with each record's mean taken out of the signals in `offset` (its least-squares
    offset, for the parameters at hand); with `zero_mean`, only its departure from the records'
    mean level, so that the offsets sum to zero and a fitted parameter keeps the common level."""

    offset: frozenset = frozenset()
    zero_mean: bool = False

    def segments(self, preds):
        segs = super().segments(preds)
        usable = lambda name, r: name in self.offset and r.size and not np.all(r == FAILED)  # noqa: E731
        common = {name: float(np.mean([r.mean() for _, n, r in segs if n == name and usable(n, r)]))
                  for name in self.offset if self.zero_mean and any(n == name and usable(n, r) for _, n, r in segs)}
        return [(k, name, r - (r.mean() - common.get(name, 0.0)) if usable(name, r) else r) for k, name, r in segs]


def _offset_residuals(res: Residuals, signal: str, zero_mean: bool = False) -> OffsetResiduals:
    o = OffsetResiduals(res.model, res.experiments, res.params, res.theta0, res.sigma, res.rows)
    o.offset, o.zero_mean = frozenset({signal}), zero_mean
    return o


def record_offsets(res: Residuals, preds, signal: str, zero_mean: bool = False) -> list[float]:
    """b_k [SI] per record: how much more the sensor reads than the model (mean of measured − model);
    0 for a record that does not measure `signal`; with zero_mean, less their mean over the records
    that measure it."""
    out, have = [0.0] * len(res.experiments), []
    for k, name, r in Residuals.segments(res, preds):
        if name == signal and r.size:
            out[k] = float(-np.mean(r) * res.sigma[name])
            have.append(k)
    if zero_mean and have:
        m = float(np.mean([out[k] for k in have]))
        out = [b - m if k in have else b for k, b in enumerate(out)]
    return out


def level_parameters(res: Residuals, result, signal: str) -> tuple[list[str], list[str]]:
    """(confounded, common): the fitted parameters whose effect on the residual is (all but
    CONFOUNDED of it) a level per record of `signal`, split by what they do across the records.
    A level that differs from record to record (a piston area at each record's own pressure) is
    what an offset per record does: it cannot be told from one. The same level in every record
    (the area at one pressure, repeated runs) is not: the offsets' differences are the sensor's,
    their common level the parameter's."""
    if result.jac is None or not res.params:
        return [], []
    rows = [(name, r.size) for _, name, r in Residuals.segments(res, result.preds)]
    confounded, common = [], []
    for j, p in enumerate(res.params):
        col, at, within, levels = result.jac[:, j], 0, 0.0, []
        for name, size in rows:
            c = col[at:at + size]
            if name == signal and size:
                within += float(np.sum((c - c.mean()) ** 2))
                levels.append(float(c.mean()))
            else:
                within += float(c @ c)
            at += size
        total = float(col @ col)
        if not (total > 0 and np.sqrt(within / total) < CONFOUNDED):
            continue
        lv = np.array(levels)
        same = lv.size > 1 and float(np.ptp(lv)) < CONFOUNDED * float(np.max(np.abs(lv)))
        (common if same else confounded).append(p.name)
    return confounded, common


def confounded_with(res: Residuals, result, signal: str) -> list[str]:
    """The fitted parameters an offset per record of `signal` cannot be told from (level_parameters)."""
    return level_parameters(res, result, signal)[0]


def account_for_sensor_offsets(model, exps, params, theta, sigma: dict, threshold: float,
                               seed: int = 0) -> tuple[list, dict]:
    """The experiments to fit (offsets taken out where they are taken) and the report
    {signal: {...}} for every output measured in two or more records."""
    report = {}
    for signal in sorted({n for e in exps for n in e.outputs}):
        have = [k for k, e in enumerate(exps) if signal in e.outputs and np.isfinite(e.outputs[signal]).any()]
        if len(have) < 2 or not params:
            continue
        rep, offsets = _one_signal(model, exps, params, theta, sigma, threshold, seed, signal)
        report[signal] = rep
        if offsets is not None:
            exps = [_shifted(e, signal, b) for e, b in zip(exps, offsets)]
    return exps, report


def _one_signal(model, exps, params, theta, sigma, threshold, seed, signal):
    plain = Residuals(model, exps, params, theta.copy(), sigma)
    base = fit(plain, starts=1, seed=seed)
    tied, common = level_parameters(plain, base, signal)   # the plain residual's sensitivities: levels and all
    zero_mean = bool(common) and not tied
    unit = model.spec.outputs[signal].unit if signal in model.spec.outputs else ""
    failed = {"unit": unit, "taken": False, "why": "a simulation of the declared model failed on these records"}
    if any(p is None for p in base.preds):   # a run failed: nothing to read offsets from
        return failed, None
    quantity = signal_quantity(model, model.spec.outputs[signal].ref) if signal in model.spec.outputs else ""
    if tied:   # told before the offsets' fit, which would only find the tied parameter's trade (1 s of the seal's)
        return {"unit": unit, "taken": False, "quantity": quantity, "confounded_with": tied, "why": (
            f"an offset per record of {signal} cannot be told from {', '.join(tied)}: within each record "
            f"{'it moves' if len(tied) == 1 else 'they move'} {signal} by a constant, as an offset does; "
            "not fitted (a record that varies what that parameter multiplies, or the parameter "
            "fixed by a measurement, would separate them)")}, None
    shifted = _offset_residuals(plain, signal, zero_mean)
    got = fit(shifted, starts=1, seed=seed, also_from=[base.values], parallel=True)
    if any(p is None for p in got.preds):
        return failed, None
    offsets = record_offsets(plain, got.preds, signal, zero_mean)
    k = 1.0 / si_factor(unit) if unit not in ("", "-") else 1.0
    measured = [signal in e.outputs and np.isfinite(e.outputs[signal]).any() for e in exps]
    rep = {"unit": unit, "offsets": {e.name: b * k for e, b, m in zip(exps, offsets, measured) if m}, "taken": False,
           "quantity": quantity}
    if zero_mean:
        rep["common_level"] = {"with": common, "why": (
            f"{', '.join(common)} {'moves' if len(common) == 1 else 'move'} {signal} by the same level in every "
            "record (one operating point): the offsets are read as the records' differences (they sum to zero), "
            f"the common level is {'its' if len(common) == 1 else 'theirs'}")}
    n_eff = n_effective(base.segments)
    d_bic = bic(got.rss, got.n, n_eff, len(params) + sum(measured) - zero_mean) - bic(base.rss, base.n, n_eff, len(params))
    rep["delta_bic"] = float(d_bic)
    if d_bic >= -threshold:
        rep["why"] = f"the records' levels differ by no more than the noise explains (ΔBIC {d_bic:+.1f})"
        return rep, None
    follows = _follows([e for e, m in zip(exps, measured) if m], [b for b, m in zip(offsets, measured) if m])
    if follows:
        name, r2 = follows
        rep["follows"] = {"input": name, "r2": r2}
        rep["why"] = (f"the records' levels differ (ΔBIC {d_bic:+.1f}) but follow {name}: a line in the records' "
                      f"mean {name} explains {r2:.0%} of them. A level that moves with the operating point is a "
                      f"force or flow the model lacks (or a parameter it does not fit), not the sensor; repeated "
                      f"runs at one {name} would tell")
        return rep, None
    rep["taken"] = True
    return rep, offsets


def _follows(exps, offsets) -> tuple[str, float] | None:
    """(input, R²) of the input whose record means a line best explains the offsets by, where that
    reaches FOLLOWS (two records at different points: always, R² = 1); None where none does."""
    b = np.asarray(offsets)
    best = None
    for name in sorted({n for e in exps for n in e.inputs if n not in e.derived}):
        if not all(name in e.inputs for e in exps):
            continue
        m = np.array([float(np.mean(e.inputs[name][1])) for e in exps])
        # its scale: its range over the records or its level (a pressure held constant has a range
        # of its noise only, and runs repeated at it differ in the mean by that noise)
        scale = max(float(np.ptp(np.concatenate([e.inputs[name][1] for e in exps]))), float(np.max(np.abs(m))), 1e-300)
        if np.ptp(m) <= SAME_POINT * scale:
            continue   # one operating point in this input: it cannot make the records differ
        a = np.vstack([m, np.ones_like(m)]).T
        fit_b = a @ np.linalg.lstsq(a, b, rcond=None)[0]
        r2 = 1.0 - float(np.sum((b - fit_b) ** 2)) / max(float(np.sum((b - b.mean()) ** 2)), 1e-300)
        if r2 >= FOLLOWS and (best is None or r2 > best[1]):
            best = (name, r2)
    return best


def _shifted(exp, signal: str, b: float):
    """The record as a zeroed sensor would have read it."""
    if signal not in exp.outputs:
        return exp
    return dataclasses.replace(exp, outputs={**exp.outputs, signal: exp.outputs[signal] - b}, _tables=exp._tables)


def sensor_words(report: dict) -> str:
    """The verdict's sentence on the measurement chain."""
    out = ""
    for signal, rep in report.items():
        if rep.get("taken"):
            reads = ", ".join(f"{b:+.2g} {rep['unit']} in {name}" for name, b in rep["offsets"].items())
            what = f"{rep['quantity']} sensor" if rep.get("quantity") else "sensor"
            out += (f" The {what} of {signal} reads {reads} (an offset per record, taken out of the data before "
                    f"the effects were chosen: ΔBIC {rep['delta_bic']:.0f}, and not following the operating point): "
                    "that part of the residual is the measurement chain's, not the machine's.")
        elif rep.get("confounded_with") or rep.get("follows"):
            out += f" On the measurement chain: {rep['why']}."
    return out


def standstill(exp, preds_of_signal, signal: str) -> dict | None:
    """The offset read where the record starts at rest (every input within REST_NOISE of its noise
    of its first value, less REST_MARGIN_S where an input is a derivative): {value [SI], rows,
    seconds}, or None where it does not start so for at least MIN_REST_ROWS samples and MIN_REST_S."""
    meas = exp.outputs.get(signal)
    if meas is None:
        return None
    end = len(exp.t)
    for name, (t, x) in exp.inputs.items():
        if name in exp.derived or x.size < 3:
            continue
        s = max(noise_level(x), 1e-12 * max(1.0, float(np.max(np.abs(x)))))
        moved = np.flatnonzero(np.abs(x - x[0]) > REST_NOISE * s)
        if moved.size:
            end = min(end, int(np.searchsorted(exp.t, t[moved[0]])))
    if exp.derived:
        end = int(np.searchsorted(exp.t, exp.t[min(end, len(exp.t) - 1)] - REST_MARGIN_S))
    rows = slice(0, end)
    ok = np.isfinite(meas[rows])
    if ok.sum() < MIN_REST_ROWS or end == 0 or exp.t[end - 1] - exp.t[0] < MIN_REST_S:
        return None
    b = float(np.mean(meas[rows][ok] - preds_of_signal[rows][ok]))
    return {"value": b, "rows": int(ok.sum()), "seconds": float(exp.t[end - 1] - exp.t[0])}
