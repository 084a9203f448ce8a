"""The hand fit beside the selection (issue 28): what an engineer fits in five minutes, so that a
user sees what the selected effects bought. It is the declared model with each component's
classical law fitted (a component's `classical_law` hook: the cylinder's eq. 8-9, F_s, C_p and v_0), by the
same least squares, on the same records and with the same parameters the calibration fits."""
from __future__ import annotations

from ...component import hook
# A component's hand-fitted law (optional hooks): classical_law, the names of its parameters,
# and classical_law_doc, the law in words (the cylinder's eq. 8-9)
from .compare import error_summary
from .fit import FitParam, Residuals, fit


def law_params(model, params) -> list[FitParam]:
    """The classical laws' parameters the calibration does not fit already, from their declared
    values (a zero C_p starts at zero: its scale is then its range's)."""
    lay, have, out = model.layout, {p.name for p in params}, []
    for comp in model.spec.components.values():
        for name in hook(comp, "classical_law", ()):
            q = f"{comp.name}.{name}"
            if q in have or q not in lay.param_index:
                continue
            p = lay.params[q]
            out.append(FitParam(q, p.quantity, p.lo, p.hi, min(max(float(lay.theta0[lay.param_index[q]]), p.lo), p.hi)))
    return out


def hand_fit(model, params, theta, experiments, sigma, seed: int = 0) -> dict | None:
    """{params: {name: value}, error: error_summary} of the classical law fitted, or None where no
    component of the circuit declares one."""
    extra = law_params(model, params)
    if not extra:
        return None
    res = Residuals(model, experiments, list(params) + extra, theta.copy(), sigma)
    got = fit(res, starts=1, seed=seed)
    return {"params": {p.name: float(v) for p, v in zip(res.params, got.values)},
            "law": "; ".join(hook(comp, "classical_law_doc", "") for comp in model.spec.components.values()
                             if hook(comp, "classical_law", ())),
            "error": error_summary(model, experiments, got.preds)}
