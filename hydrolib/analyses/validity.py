"""Warnings where a result leaves the model's validity: sentences for the console and summary.json.

Generic checks over the nets (a pressure the fluid cannot hold), and each component's own (a
cylinder driven past its stroke); none knows a component by its type name.
"""
from __future__ import annotations

import numpy as np

from ..rules import si_at, spans  # noqa: F401  (spans: what components use)

TENSION = -1e5   # [Pa] gauge: about -1 bar, below which oil would have cavitated (vapour pressure)
BURST = 2000e5   # [Pa] 2000 bar: beyond the rating of any industrial hydraulic component (chosen)


def read_ratings(model) -> dict[str, float]:
    """The circuit's `ratings: {NET: pressure}`: the rated pressure of what is on each net [Pa]."""
    spec = model.spec
    src, sec = spec.source, spec.sections.get("ratings")
    if sec is None:
        return {}
    if not isinstance(sec, dict):
        raise src.error(("ratings",), "ratings is a mapping NET: pressure (e.g. piston_side: 250 bar)")
    out = {}
    for net, value in sec.items():
        if f"{net}.p" not in model.layout.records:
            nets = sorted(r[:-2] for r in model.layout.records if r.endswith(".p"))
            raise src.error(("ratings", net), f"no hydraulic net '{net}' (nets: {', '.join(nets)})")
        p = si_at(src, ("ratings", net), value, "pressure")
        if not p > 0:
            raise src.error(("ratings", net), f"a rating is a positive pressure, got {value!r}")
        out[net] = p
    return out


def validity_warnings(sol) -> list[str]:
    model = sol.model
    out = []
    ratings = read_ratings(model)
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
        rated = ratings.get(name[:-2])
        if rated is not None and (p > rated).any():
            t0, t1 = spans(sol.t, p > rated)
            out.append(f"{label} above its rating of {rated / 1e5:g} bar from {t0:.1f} s to {t1:.1f} s, maximum "
                       f"{p.max() / 1e5:.4g} bar: what is on that net is overloaded (ratings: in the circuit)")
        high = p > BURST
        if high.any():
            t0, t1 = spans(sol.t, high)
            out.append(f"{label} above 2000 bar from {t0:.1f} s to {t1:.1f} s, maximum {p.max() / 1e5:.3g} bar: "
                       "beyond any component's rating; a closed volume keeps being filled, or a stop is hit")
    for comp in model.spec.components.values():
        out += comp.check(sol)
    return out
