"""Is a run converged? The same run at a tenth of every tolerance (rtol and each state's atol),
and how far each declared metric moved: what `hydro simulate --check-convergence` reports."""
from __future__ import annotations

import dataclasses

from ..solve.simulate import simulate
from .metrics import evaluate

TIGHTER = 0.1      # the second run's tolerances, relative to the first's
MOVED = 0.01       # (chosen) a metric that moves by more than 1 % is not converged


def relative_change(a: float, b: float, floor: float = 0.0) -> float:
    """|a − b| relative to the larger of the two; 0 where the change is within `floor`, what the
    solver resolves of that quantity (a drift of 4e-17 m that moves 10 % is rounding)."""
    scale = max(abs(a), abs(b))
    return abs(a - b) / scale if scale > 0 and abs(a - b) > floor else 0.0


def resolution(model, metric, options) -> float:
    """What the solver resolves of a metric [its display unit]: the absolute tolerance of a state of
    the signal's quantity, over the window's length for an integral of it; 0 where none says."""
    from ..component import state
    lay = model.layout
    atols = [a for a, q in zip(lay.atol, lay.state_quantity) if q == metric.quantity]
    atol = (min(atols) if atols else state("x", metric.quantity, "").atol) * options.atol_scale
    if metric.kind in ("oscillation", "energy", "overshoot", "settling_time"):
        return 0.0
    span = (metric.window[1] - metric.window[0]) if metric.window else 1.0
    return atol / metric.scale * (span if metric.kind == "integral" else 1.0)


def convergence_check(model, values, t_end, options, metrics, found: dict) -> dict:
    """{"rtol", "tight_rtol", "metrics": {name: {value, tight, relative_change}}, "worst", "warnings"}."""
    tight = dataclasses.replace(options, rtol=options.rtol * TIGHTER, atol_scale=options.atol_scale * TIGHTER)
    again = evaluate(simulate(model, t_end, values, options=tight), metrics)
    rows = {n: {"value": v, "tight": again[n],
                "relative_change": relative_change(v, again[n], resolution(model, metrics[n], options))}
            for n, v in found.items()}
    worst = max(rows, key=lambda n: rows[n]["relative_change"], default=None)
    warnings = [f"metric '{n}' moves {r['relative_change']:.2%} at a tenth of the solver's tolerances "
                f"({r['value']:.6g} -> {r['tight']:.6g} {metrics[n].reported_unit}): not converged at these "
                "tolerances; tighten them in the circuit (solver: {rtol: ..., atol: {QUANTITY: ...}})"
                for n, r in rows.items() if r["relative_change"] > MOVED]
    return {"rtol": options.rtol, "tight_rtol": tight.rtol, "metrics": rows, "worst": worst,
            "worst_change": rows[worst]["relative_change"] if worst else 0.0, "warnings": warnings}
