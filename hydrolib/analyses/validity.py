"""Warnings where a result leaves the model's validity: sentences for the console and summary.json.

Generic checks over the nets (a pressure the fluid cannot hold), and each component's own (a
cylinder driven past its stroke); none knows a component by its type name.
"""
from __future__ import annotations

import numpy as np

from ..component import Run, hook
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


CAVITATION_HINT = ("the fluid cannot hold tension; the model has no cavitation, as in the paper: switch on the "
                   "fluid's cavitation effect (fluid: {effects: {cavitation: {}}})")


def _state_pressures(sol):
    """Per component, its states that are pressures but no net's (a segmented line's inner nodes):
    (component, [(state name, doc)], pressures over the run, one column each)."""
    model, lay = sol.model, sol.model.layout
    groups: dict[str, list[int]] = {}
    for k, name in enumerate(lay.states):
        if lay.state_quantity[k] == "pressure" and name not in lay.records:
            groups.setdefault(name.partition(".")[0], []).append(k)
    for comp, ks in groups.items():
        c = model.spec.components.get(comp)
        docs = {s.name: s.doc for s in (c.states if c is not None else ())}
        names = [(lay.states[k], docs.get(lay.states[k].partition(".")[2], "")) for k in ks]
        yield comp, names, sol.y[:, ks]


def _net_warnings(sol, ratings) -> list[str]:
    out = []
    aliases = {sig.ref: name for name, sig in sol.model.spec.outputs.items()}
    for i, name in enumerate(sol.model.layout.records):
        if not (name.endswith(".p") and sol.model.layout.record_quantity[i] == "pressure"):
            continue
        p = sol.rec[:, i]
        label = f"{name[:-2]} ({aliases[name]})" if name in aliases else name[:-2]
        out += _tension(sol.t, label, p) + _burst(sol.t, label, p)
        rated = ratings.get(name[:-2])
        if rated is not None and (p > rated).any():
            t0, t1 = spans(sol.t, p > rated)
            out.append(f"{label} above its rating of {rated / 1e5:g} bar from {t0:.1f} s to {t1:.1f} s, maximum "
                       f"{p.max() / 1e5:.4g} bar: what is on that net is overloaded (ratings: in the circuit)")
    return out


def _tension(t, label, p) -> list[str]:
    bad = p < TENSION
    if not bad.any():
        return []
    t0, t1 = spans(t, bad)
    return [f"{label} below -1 bar from {t0:.1f} s to {t1:.1f} s, minimum {p.min() / 1e5:.0f} bar: {CAVITATION_HINT}"]


def _burst(t, label, p) -> list[str]:
    high = p > BURST
    if not high.any():
        return []
    t0, t1 = spans(t, high)
    return [f"{label} above 2000 bar from {t0:.1f} s to {t1:.1f} s, maximum {p.max() / 1e5:.3g} bar: "
            "beyond any component's rating; a closed volume keeps being filled, or a stop is hit"]


def _node_warnings(sol) -> list[str]:
    """One warning per component for its inner pressures: the worst node, and how many more."""
    out = []
    for comp, names, p in _state_pressures(sol):
        for series, worst, test, check in ((p.min(axis=1), int(np.argmin(p.min(axis=0))), p < TENSION, _tension),
                                           (p.max(axis=1), int(np.argmax(p.max(axis=0))), p > BURST, _burst)):
            name, doc = names[worst]
            more = int(test.any(axis=0).sum()) - 1
            label = f"{name} ({doc})" if doc else name
            label += f" and {more} more of {comp}'s {len(names)} inner nodes" if more > 0 else ""
            out += check(sol.t, label, series)
    return out


def validity_warnings(sol) -> list[str]:
    model = sol.model
    out = _net_warnings(sol, read_ratings(model)) + _node_warnings(sol)
    for comp in model.spec.components.values():
        # check(run): sentences where its results leave its validity (a Run: signals by name)
        out += hook(comp, "check", lambda run: [])(Run.of(sol))
    return out
