"""Model against data: predictions at the sample times, residuals, and the error E per signal."""
from __future__ import annotations

import numpy as np

from ...errors import SolverError
from ...compile.model import signal_quantity
from ...units import column_unit
from ...solve.simulate import SolverOptions, simulate, simulate_batch

# fits differentiate the simulation numerically: its own error must sit far below the FD step
FIT_OPTIONS = SolverOptions(rtol=1e-6)


def predict(model, exp, theta, options=FIT_OPTIONS):
    """The model's outputs at the experiment's sample times, and the solution (None if it failed)."""
    try:
        sol = simulate(model, exp.t_end, theta=theta, data=exp.inputs, options=options, t_out=exp.t,
                       table=exp.table(model))
    except SolverError:
        return None, None
    return _at_samples(exp, sol), sol


def predict_batch(model, exp, thetas, options=FIT_OPTIONS):
    """Many thetas against one experiment, in parallel; None for a failed run."""
    sols = simulate_batch(model, thetas=thetas, t_end=exp.t_end, options=options, data=exp.inputs, t_out=exp.t,
                          table=exp.table(model), keep=list(exp.outputs))
    return [None if s is None else _at_samples(exp, s) for s in sols]


def _at_samples(exp, sol) -> dict[str, np.ndarray]:
    """The outputs at the data's own sample times (the solution was computed at exactly those)."""
    k = sol.t.size - exp.t.size   # 1 if t = 0 was put in front of the data's first sample
    return {n: sol[n][k:] for n in exp.outputs}


def signal_unit(model, name) -> tuple[str, float]:
    """(unit, factor to that unit) of a declared output."""
    sig = model.spec.outputs[name]
    return column_unit(signal_quantity(model, sig.ref), sig.unit if sig.unit not in ("", "-") else "")


def error_summary(model, experiments, predictions) -> dict:
    """E = {total_nrmse, signals: {name: {rms, unit, nrmse, bias, rms_about_bias}}}, pooled over the
    experiments.

    nrmse is the RMS divided by the range of the measured signal; total_nrmse is their mean. bias is
    the mean of model − measured, rms_about_bias the RMS with it removed (both in the unit).
    """
    pooled: dict[str, tuple[list, list]] = {}
    for exp, pred in zip(experiments, predictions):
        for name, meas in exp.outputs.items():
            ok = np.isfinite(meas)
            res, vals = pooled.setdefault(name, ([], []))
            model_vals = pred[name][ok] if pred is not None else np.full(ok.sum(), np.nan)
            res.append(model_vals - meas[ok])
            vals.append(meas[ok])
    signals = {}
    for name, (res, vals) in pooled.items():
        r, v = np.concatenate(res), np.concatenate(vals)
        unit, k = signal_unit(model, name)
        rms = float(np.sqrt(np.mean(r ** 2)))
        span = float(np.ptp(v)) or 1.0
        # the mean error apart: an offset the same in every state of motion is a sensor's zero or a
        # missing constant force, not a dynamic effect (the seal at 3 bar: 0.83 of its 1.13 N)
        bias = float(np.mean(r))
        signals[name] = {"rms": rms * k, "unit": unit, "nrmse": rms / span, "bias": bias * k,
                         "rms_about_bias": float(np.std(r)) * k}
    total = float(np.mean([s["nrmse"] for s in signals.values()])) if signals else float("nan")
    return {"total_nrmse": total, "signals": signals}
