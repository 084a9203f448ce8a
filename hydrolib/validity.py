"""Warnings where a result leaves the model's validity: sentences for the console and summary.json.

Generic checks over the nets (a pressure the fluid cannot hold), and each component's own (a
cylinder driven past its stroke); none knows a component by its type name.
"""
from __future__ import annotations

import numpy as np

TENSION = -1e5   # [Pa] gauge: about -1 bar, below which oil would have cavitated (vapour pressure)
BURST = 2000e5   # [Pa] 2000 bar: beyond the rating of any industrial hydraulic component (chosen)


def spans(t: np.ndarray, bad: np.ndarray) -> tuple[float, float]:
    """First and last time of a violation."""
    i = np.nonzero(bad)[0]
    return float(t[i[0]]), float(t[i[-1]])


def validity_warnings(sol) -> list[str]:
    model = sol.model
    out = []
    aliases = {sig.ref: name for name, sig in model.spec.outputs.items()}
    for i, name in enumerate(model.layout.records):
        if not (name.endswith(".p") and model.layout.record_quantity[i] == "pressure"):
            continue
        p = sol.rec[:, i]
        label = f"{name[:-2]} ({aliases[name]})" if name in aliases else name[:-2]
        bad = p < TENSION
        if bad.any():
            t0, t1 = spans(sol.t, bad)
            out.append(f"{label} below -1 bar from {t0:.1f} s to {t1:.1f} s, minimum {p.min() / 1e5:.0f} bar: "
                       "the fluid cannot hold tension; the model has no cavitation, as in the paper: switch on "
                       "the fluid's cavitation effect")
        high = p > BURST
        if high.any():
            t0, t1 = spans(sol.t, high)
            out.append(f"{label} above 2000 bar from {t0:.1f} s to {t1:.1f} s, maximum {p.max() / 1e5:.3g} bar: "
                       "beyond any component's rating; a closed volume keeps being filled, or a stop is hit")
    for comp in model.spec.components.values():
        out += comp.check(sol)
    return out
