"""Measured inputs are measurements too: where an input sensor's noise reaches an output.

A circuit driven by data is driven by what the input sensors read, noise and all. That noise
passes into the outputs, multiplied where the model amplifies it (a CBV's pilot pressure by its
pilot ratio) and summed where it integrates it (a closed volume's pressure is the integral of the
measured flow: white noise on a flow meter becomes a random walk of several bar). Such an error is
not an effect the model lacks, and no effect may be fitted to it.

Per record, before any fit:
1. each measured input's noise σ (`noise_level`, the second difference's MAD);
2. its reach: the model as written runs REPLICAS times on the inputs with fresh noise of that σ
   added; the spread of each output across the runs is what the inputs' noise alone makes of it;
3. where that spread, averaged over PERSIST samples (below), reaches REACH times the output's own
   noise, the noisy inputs are smoothed
   (`smooth`: a Whittaker smoother whose weight is set so that what it takes away is the
   sensor's noise and no more: a constant pressure stays constant, a ramp stays a ramp), and the
   reach is measured again on the smoothed inputs (each replica smoothed with the same weight);
4. output samples where the smoothed inputs' noise still moves the output by more than its own
   noise, persistently (the replicas' deviations averaged over PERSIST samples: a white error
   averages out in a fit, an integrated one is a bias over the whole stretch), leave the fit (NaN,
   as a missing sample): the residual there belongs to the inputs.
What was done is reported (`input_noise` in calibration.json, and the verdict).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .compare import predict
from .fit import noise_level

REPLICAS = 8     # runs with fresh input noise: the spread's own error is ~1/sqrt(2·8) = 25 %
REACH = 2.0      # smooth the inputs where their noise moves an output lastingly by twice its own
                 # noise: a deviation that the selection would take for an effect (the maximum of
                 # an 8-run spread over thousands of samples overshoots its level by ~1.5, so at 1
                 # white scatter would trigger it: the real seal records' lasting reach is 0.9-1.2 σ)
PERSIST = 50     # samples: the window over which an error that persists is told from one that
                 # averages out (the replicas' deviations are averaged over it before their spread)
MIN_RUN = 20     # samples: a stretch shorter than that is a spike in the spread, not an integration
SEED = 20261217  # the replicas' noise: the same calibration twice gives the same answer


def account_for_input_noise(model, exps, sigma: dict) -> tuple[list, dict]:
    """The experiments to fit (inputs smoothed and samples left out where the inputs' noise
    dominates) and the report {record: {...}}; records whose inputs do not matter are unchanged."""
    out, report = [], {}
    for exp in exps:
        new, rep = _one_record(model, exp, sigma)
        out.append(new)
        if rep:
            report[exp.name] = rep
    return out, report


def _one_record(model, exp, sigma):
    noise = {n: noise_level(x) for n, (t, x) in exp.inputs.items() if n not in exp.derived}
    noise = {n: s for n, s in noise.items() if s > 1e-6 * max(1e-300, np.ptp(exp.inputs[n][1]))}
    if not noise:
        return exp, None
    rng = np.random.default_rng(SEED)
    spread, lasting = _reach(model, exp, noise, rng, None)
    if spread is None or all(np.nanmax(s) < REACH * sigma[n] for n, s in lasting.items()):
        return exp, None   # white scatter adds to the noise and averages out in a fit: nothing to do
    # the smoother counts samples, not seconds: an input sampled at an unsteady rate (gaps where a
    # sensor dropped out) is left as measured, and the report says so
    unsteady = sorted(n for n in noise if not _steady(exp.inputs[n][0]))
    weights = {n: smoothing_weight(exp.inputs[n][1], s) for n, s in noise.items() if n not in unsteady}
    smoothed = {n: (exp.inputs[n][0], smooth(exp.inputs[n][1], w)) for n, w in weights.items()}
    new = _with(exp, inputs={**exp.inputs, **smoothed})
    spread_after, left = _reach(model, new, noise, rng, weights)
    left = left or {}
    outputs, left_out = dict(new.outputs), {}
    for name, s in left.items():
        # where the raw inputs' noise moves the output lastingly the smoothed replicas can miss it:
        # the slow part of a random walk passes any smoother, and where the model sits at a bound
        # (oil at its vapour pressure, after the measured flow's noise has drained a closed volume)
        # fresh noise cannot move it, so their spread there is small while the error is not
        over = (s > sigma[name]) | (lasting[name] > sigma[name])
        bad = _long_runs(_close_gaps(over, 2 * PERSIST), MIN_RUN)
        if bad.any():
            outputs[name] = np.where(bad, np.nan, outputs[name])
            left_out[name] = _spans(exp.t, bad)
    # what the smoothed inputs' noise still leaves in each output where it is fitted: slow (it is
    # integrated or filtered by the circuit), so a residual at that level is not white and need
    # not be; an effect must explain more than that
    floor = {n: float(np.sqrt(np.mean(s[np.isfinite(outputs[n])] ** 2))) if np.isfinite(outputs[n]).any() else 0.0
             for n, s in (spread_after or {}).items()}
    new = _with(new, outputs=outputs, input_floor=floor)
    rep = {"inputs": {n: {"noise": s, "smoothing_weight": weights.get(n, 0.0)} for n, s in noise.items()},
           "reach_before": {n: float(np.nanmax(s)) for n, s in spread.items()},
           "lasting_before": {n: float(np.nanmax(s)) for n, s in lasting.items()},
           "reach_after": {n: float(np.nanmax(np.where(np.isfinite(new.outputs[n]), s, 0.0))) for n, s in left.items()},
           "left_out": left_out, "unsteady": unsteady, "floor": floor}
    return new, rep


def _steady(t) -> bool:
    """Samples at one rate, to within a tenth of a step."""
    dt = np.diff(t)
    return dt.size > 0 and float(np.ptp(dt)) <= 0.1 * float(np.median(dt))


def _reach(model, exp, noise, rng, weights) -> tuple[dict | None, dict | None]:
    """Each output's spread (per sample) over REPLICAS runs with fresh noise on the noisy inputs
    (smoothed with `weights`, if given, as the record's own inputs were), and its lasting part:
    the spread of the runs' deviations from their mean averaged over PERSIST samples."""
    runs = []
    for _ in range(REPLICAS):
        inputs = dict(exp.inputs)
        for n, s in noise.items():
            t, x = exp.inputs[n]
            x = x + rng.normal(0.0, s, x.size)
            inputs[n] = (t, smooth(x, weights[n]) if weights and n in weights else x)
        pred, _ = predict(model, _with(exp, inputs=inputs), model.theta())
        if pred is not None:
            runs.append(pred)
    if len(runs) < 3:
        return None, None   # the model fails on noisy inputs: nothing to tell from here
    spread, lasting = {}, {}
    box = np.ones(PERSIST) / PERSIST
    for n in exp.outputs:
        dev = np.array([r[n] for r in runs])
        dev -= dev.mean(axis=0)
        spread[n] = np.sqrt((dev ** 2).sum(axis=0) / (len(runs) - 1))
        dev = np.array([np.convolve(d, box, mode="same") for d in dev])
        lasting[n] = np.sqrt((dev ** 2).sum(axis=0) / (len(runs) - 1))
    return spread, lasting


def smooth(x: np.ndarray, lam: float) -> np.ndarray:
    """Whittaker's smoother (Eilers 2003): z minimising |x - z|² + lam |Δ²z|², one banded
    Cholesky solve (scipy.linalg.solveh_banded) of (I + lam DᵀD) z = x, D the second difference.
    For samples at a steady rate. Why not scipy's make_smoothing_spline: with its weight chosen by
    cross-validation it took 4 s for one 4 500-sample input, and 0.11 s with the weight given;
    this takes 1 ms, and the weight comes from the sensor's noise instead (smoothing_weight)."""
    from scipy.linalg import solveh_banded
    n = x.size
    if n < 5 or lam <= 0.0:
        return x.copy()
    main = np.full(n, 6.0)
    main[[0, -1]], main[[1, -2]] = 1.0, 5.0
    off1 = np.full(n, -4.0)
    off1[[1, -1]] = -2.0
    ab = np.vstack([np.r_[0.0, 0.0, np.ones(n - 2)] * lam, off1 * lam, 1.0 + main * lam])
    return solveh_banded(ab, x)


def smoothing_weight(x: np.ndarray, sigma: float) -> float:
    """The weight that minimises the smoother's estimated error against the truth (Mallows' Cp,
    which is Stein's unbiased risk estimate for a linear smoother): |x - z|² + 2 σ² tr(H), H the
    smoother's hat matrix, over a grid in log10(lam). tr(H) is the sum over its eigenvalues,
    1/(1 + lam (2 - 2 cos ω)²) at the n frequencies of the second difference (the cosine basis
    diagonalises DᵀD up to its two end rows; the trace is exact to a few counts in n). Why not the
    discrepancy principle (|x - z| = σ√n): on a constant signal every weight above some value takes
    away σ to within the sample's own scatter, so it stopped short of the constant."""
    n = x.size
    omega = np.pi * np.arange(n) / n
    eig = (2.0 - 2.0 * np.cos(omega)) ** 2
    best, best_lam = np.inf, 0.0
    for e in np.arange(-4.0, 14.01, 0.25):
        lam = 10.0 ** e
        risk = np.sum((x - smooth(x, lam)) ** 2) + 2.0 * sigma ** 2 * np.sum(1.0 / (1.0 + lam * eig))
        if risk < best:
            best, best_lam = risk, lam
    return best_lam


def _with(exp, **changes):
    return dataclasses.replace(exp, _tables={}, **changes)


def _runs(mask) -> list[tuple[int, int]]:
    """(start, end) of each run of True in mask, end exclusive."""
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(int), 0]))
    return list(zip(edges[::2], edges[1::2]))


def _close_gaps(bad, n) -> np.ndarray:
    """bad with gaps of fewer than n Falses between two runs of Trues filled: the spread of eight
    runs is itself uncertain, and an integrator's stretch is one piece (a closed volume's pressure
    drifts until the valve opens)."""
    out = bad.copy()
    for a, b in _runs(~bad):   # runs of False, bounded by Trues on both sides
        if 0 < a and b < bad.size and b - a < n:
            out[a:b] = True
    return out


def _long_runs(bad, n) -> np.ndarray:
    """bad with its runs of fewer than n Trues cleared."""
    out = np.zeros_like(bad)
    for a, b in _runs(bad):
        if b - a >= n:
            out[a:b] = True
    return out


def _spans(t, bad) -> list[list[float]]:
    """[[t0, t1], ...] of the runs of True in bad."""
    return [[float(t[a]), float(t[b - 1])] for a, b in _runs(bad)]


def input_noise_json(model, report: dict) -> dict:
    """The report in the inputs' and outputs' own units (bar, l/min, ...)."""
    from ..metrics import signal_unit as unit_of_signal   # an input's or output's unit, SI per unit
    from .compare import signal_unit
    out = {}
    for record, rep in report.items():
        inputs = {}
        for n, d in rep["inputs"].items():
            unit, si = unit_of_signal(model, n)
            inputs[n] = {"noise": {"value": d["noise"] / si, "unit": unit}, "smoothing_weight": d["smoothing_weight"]}
        reach = {}
        for n in rep["reach_before"]:
            unit, k = signal_unit(model, n)
            reach[n] = {"before_smoothing": rep["reach_before"][n] * k, "lasting": rep["lasting_before"][n] * k,
                        "after": rep["reach_after"].get(n, 0.0) * k, "unit": unit}
        out[record] = {"inputs": inputs, "reach": reach, "left_out": rep["left_out"],
                       "not_smoothed_unsteady_rate": rep.get("unsteady", [])}
    return out


def input_noise_words(report: dict) -> str:
    """A sentence per record for the verdict."""
    words = []
    for record, rep in report.items():
        if rep["not_smoothed_unsteady_rate"]:
            words.append(f" In {record}, {', '.join(rep['not_smoothed_unsteady_rate'])} are sampled at an unsteady "
                         "rate: their noise is neither estimated against the outputs nor smoothed.")
        noisy = ", ".join(f"{n} ({d['noise']['value']:.2g} {d['noise']['unit']})" for n, d in rep["inputs"].items())
        reach = "; ".join(f"{n} {r['before_smoothing']:.2g} {r['unit']} before smoothing, {r['after']:.2g} after"
                          for n, r in rep["reach"].items())
        left = "; ".join(f"{n} over " + ", ".join(f"{a:.2f}-{b:.2f} s" for a, b in spans)
                         for n, spans in rep["left_out"].items() if spans)
        words.append(f" In {record}, the inputs the model is driven by are noisy: {noisy}. Their noise alone moves "
                     f"the outputs by up to {reach}; they were smoothed to their sensors' noise"
                     + (f", and {left} left the fit, where the model integrates what noise is left (a closed "
                        "volume sums a flow meter's noise into a random walk)." if left else "."))
    return "".join(words)
