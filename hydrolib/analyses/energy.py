"""Where the energy goes over a duty cycle: every component's energy in, out and what it keeps or
burns, by phase of the cycle, from the power records the compiler writes at every port.

The compiler records, for each port of each component, the power it draws from the net there
(`comp.power_PORT` [W]: −p·q of the flows it puts into a hydraulic net, −v·F of the forces it puts
on a mechanism, +v·ΣF for what owns the motion, +p·ΣQ of the others for what holds a pressure)
and for each net with a volume the power its oil stores (`net.stored_power` = p·ΣQ). These sum to
zero at every instant, by construction, so their integrals over any phase balance to rounding:
what the sources give is what the components burn (valves, orifices, reliefs, friction), what the
loads take (work on a mass, a boom, an inertia) and what the oil stores. A component with its own
drive (a pump's shaft) names the record of that input power (`energy_input`): its own losses are
that input less the hydraulic power it delivers.

Roles (a component's `energy_role`): source, load, storage, boundary, or loss (the default).
"""
from __future__ import annotations

import numpy as np

from ..component import hook


# The energy audit's hooks on a component (component.hook), each optional:
#   energy_role   what the audit counts it as: loss (burns what it draws: a valve, an orifice,
#                 friction; the default), source, load (work on a mechanism), storage, boundary (a tank)
#   energy_input  a source with a drive of its own: the record of that drive's power [W] (its own
#                 losses are that input less what it delivers); "" where it has none
def energy_role(comp) -> str:
    return hook(comp, "energy_role", "loss")


def energy_input(comp) -> str:
    return hook(comp, "energy_input", "")

def power_records(model) -> dict[str, dict[str, str]]:
    """{component: {port: record}} of the per-port power records, and {"": {net: record}} of the
    nets' stored power."""
    out: dict[str, dict[str, str]] = {}
    for name in model.layout.records:
        head, _, tail = name.rpartition(".")
        if tail.startswith("power_") and head in model.spec.components:
            out.setdefault(head, {})[tail[len("power_"):]] = name
        elif tail == "stored_power":
            out.setdefault("", {})[head] = name
    return out


def _integral(t, x, w) -> float:
    return float(np.trapezoid(x[w], t[w])) if w.sum() > 1 else 0.0


def phases_of(model, t_end: float) -> dict[str, tuple[float, float]]:
    """The circuit's declared phases (`phases: {NAME: [start, end]}`), and the whole cycle."""
    declared = model.spec.phases
    return {"cycle": (0.0, t_end), **{k: v for k, v in declared.items() if v[0] < t_end}}


def energy_audit(sol) -> dict:
    """{"phases": {phase: {"components": {name: {role, in_J, out_J, net_J, loss_J, share}},
    "stored_J", "supplied_J", "balance_J"}}, "supplied_J", "balance"}: per phase, each component's
    energy through its ports (in: drawn, out: given back), what it keeps or burns (net = in − out;
    a source's loss is its own drive's input less what it delivers), its share of what was supplied
    (by the sources, and by a load or a store that gives energy back: a lowered mass), and the
    balance: Σ nets over every component and the oil (0 to rounding)."""
    model, t = sol.model, sol.t
    recs = power_records(model)
    stores = [sol[r] for r in recs.get("", {}).values()]      # each column read once, for every phase
    powers = {name: [sol[r] for r in ports.values()] for name, ports in recs.items() if name}
    drives = {name: sol[f"{name}.{energy_input(model.spec.components[name])}"] for name in powers
              if energy_input(model.spec.components[name])}
    rows = {}
    for phase, (a, b) in phases_of(model, float(t[-1])).items():
        w = (t >= a) & (t <= b)
        comps, stored = {}, sum(_integral(t, x, w) for x in stores)
        for name, columns in powers.items():
            comp = model.spec.components[name]
            e_in = sum(_integral(t, np.maximum(p, 0.0), w) for p in columns)
            e_out = sum(_integral(t, np.maximum(-p, 0.0), w) for p in columns)
            drive = _integral(t, drives[name], w) if name in drives else None
            net = e_in - e_out
            comps[name] = {"role": energy_role(comp), "in_J": e_in, "out_J": e_out, "net_J": net,
                           "loss_J": (drive + net) if drive is not None else (net if energy_role(comp) == "loss" else 0.0),
                           "drive_J": drive}
        supplied = sum(_given(c) for c in comps.values())
        for c in comps.values():
            c["share"] = (c["loss_J"] if c["role"] in ("loss", "source") else c["net_J"]) / supplied if supplied else 0.0
        balance = sum(c["net_J"] for c in comps.values()) + stored
        rows[phase] = {"components": comps, "stored_J": stored, "supplied_J": supplied, "balance_J": balance}
    cycle = rows["cycle"]
    scale = max(abs(cycle["supplied_J"]), max((abs(c["in_J"]) for c in cycle["components"].values()), default=0.0))
    return {"phases": rows, "supplied_J": cycle["supplied_J"],
            "balance": abs(cycle["balance_J"]) / scale if scale else 0.0}


def _given(c) -> float:
    """What a component gives the circuit over a phase [J]: a source's drive (or what it delivers),
    a load's or a store's energy given back (a lowered mass, an emptied accumulator); 0 for the rest."""
    if c["role"] == "source":
        return c["drive_J"] if c["drive_J"] is not None else -c["net_J"]
    return max(0.0, -c["net_J"]) if c["role"] in ("load", "storage") else 0.0


def energy_rows(audit: dict) -> list[list]:
    """energy.csv: phase, component, role, in, out, net, loss [J] and share of the supplied [%]."""
    out = [["phase", "component", "role", "in [J]", "out [J]", "net [J]", "loss [J]", "share [%]"]]
    for phase, row in audit["phases"].items():
        for name, c in sorted(row["components"].items(), key=lambda kv: -abs(kv[1]["loss_J"])):
            out.append([phase, name, c["role"], *(f"{c[k]:.6g}" for k in ("in_J", "out_J", "net_J", "loss_J")),
                        f"{100 * c['share']:.3f}"])
        out.append([phase, "(oil stored)", "storage", "", "", f"{row['stored_J']:.6g}", "", ""])
    return out
