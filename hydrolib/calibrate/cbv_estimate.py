"""The paper's own identification of the CBV spring stiffness from a bench test (eq. 14-16).

ξ_est1 = Q / (Cv √(p2 − p1)) (eq. 14) from the flow, and ξ_est2 = (p2 + ψ p3 − p_cr)/k_s (eq. 15)
from the pressures; k_s is the value that matches them best. In least squares over the samples
where the valve is partly open, 1/k_s = Σ a·ξ_est1 / Σ a² with a = p2 + ψ p3 − p_cr.
"""
from __future__ import annotations

import numpy as np


def spring_stiffness_eq14_16(model, experiments, open_range=(0.05, 0.95)) -> dict | None:
    """k_s [Pa] by eq. 14-16, or None when the data or the circuit is not a CBV bench."""
    cbvs = model.spec.component_of_type("counterbalance_valve")
    if len(cbvs) != 1:
        return None
    th, name = model.theta(), cbvs[0].name
    psi, p_cr, cv = (model.value(th, f"{name}.{k}") for k in ("pilot_ratio", "crack_pressure", "flow_coefficient"))
    num = den = 0.0
    n = 0
    for exp in experiments:
        if not ({"Q", "p1", "p3"} <= set(exp.inputs) and "p2" in exp.outputs):
            return None
        q, p1, p3 = (np.interp(exp.t, *exp.inputs[k]) for k in ("Q", "p1", "p3"))
        p2 = exp.outputs["p2"]
        dp = p2 - p1
        with np.errstate(invalid="ignore", divide="ignore"):
            xi1 = q / (cv * np.sqrt(np.where(dp > 1e5, dp, np.nan)))       # eq. 14
        a = p2 + psi * p3 - p_cr                                              # eq. 15 times k_s
        ok = np.isfinite(xi1) & (xi1 > open_range[0]) & (xi1 < open_range[1]) & (a > 0)
        num, den, n = num + float(a[ok] @ a[ok]), den + float(a[ok] @ xi1[ok]), n + int(ok.sum())
    if n < 10 or den <= 0:
        return None
    return {"value": num / den, "samples": n}
