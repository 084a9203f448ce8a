"""Where each symbol stands: the layout conventions of an ISO 1219-2 circuit diagram, read from the
netlist.

Energy flows upwards. Along the bottom the power unit: what sets a pressure or a flow (a supply, a
pump, a tank) and what hangs between them (the main relief, the pump line). Above it the control
valves side by side, a valve bank. Above each valve its function's chain (load-holding valve, lines,
reliefs), and on top the actuator with its load beside it: one column per function. A function's
signal sources and controller stand to the left of its valve, a row above the bank, off the power
path.

A component's role is read from its ports, never from its type:
- power: a source of pressure or flow (its `schematic_source` hook, True), or a boundary whose hydraulic ports all
  set their pressure (a tank);
- actuator: hydraulic ports and a moving one (a cylinder, a motor);
- load: moving ports and no hydraulic one (a mass, a boom, an inertia);
- valve: hydraulic ports and a signal input (a proportional or a switching valve);
- signal: signal ports only; everything else is inline (lines, reliefs, checks, the CBV).

Positions are in drawing units (a plain symbol's box is 1.0 × 0.7), y up.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

from ..component import HYDRAULIC, MOTION_DOMAINS, SIGNAL, hook

GAP_X = 0.8        # clear between two footprints in a row: room for a line and its label
GAP_Y = 1.0        # between two rows' boxes
TRUNK_ROOM = 0.3   # added under the bank for each gallery drawn as a straight trunk


def role(comp) -> str:
    hydraulic = [p for p in comp.ports if p.domain == HYDRAULIC]
    domains = {p.domain for p in comp.ports}
    if not hydraulic and domains <= {SIGNAL}:
        return "signal"
    if hook(comp, "schematic_source", False) or (hydraulic and all(p.role == "pressure" for p in hydraulic)):
        return "power"
    if hydraulic and domains & set(MOTION_DOMAINS):
        return "actuator"
    if not hydraulic:
        return "load"
    if any(p.domain == SIGNAL and p.role == "in" for p in comp.ports):
        return "valve"
    return "inline"


@dataclass
class Function:
    """One column: an actuator (or a valve without one) and what the layout hangs on it."""
    root: str
    depth: dict = field(default_factory=dict)    # hydraulic member -> hops from the root
    loads: list = field(default_factory=list)
    signals: list = field(default_factory=list)  # nearest to the valve first


def neighbours(spec, comp, domains, roles=None) -> list:
    """(own port, other component, its port, net size) over nets of the given domains; given the
    roles, not over a net of the power unit (one a power part is on: the bank's galleries)."""
    out = []
    for net, ports in spec.nets.items():
        own = [p for c, p in ports if c == comp]
        if roles and any(roles[c] == "power" for c, _ in ports):
            continue
        if own and spec.components[comp].port(own[0]).domain in domains:
            out += [(own[0], c, p, len(ports)) for c, p in ports if c != comp]
    return out


def functions(spec, roles) -> tuple[list[Function], list[str]]:
    """The columns, and what belongs to no column (the power unit and what hangs on it)."""
    comps = list(spec.components)
    claim: dict = {}
    cols = []
    roots = [c for c in comps if roles[c] == "actuator"]
    for root in roots + [c for c in comps if roles[c] == "valve"]:
        if root in claim:
            continue
        f = Function(root)
        f.depth[root] = 0
        queue = deque([root])
        while queue:
            c = queue.popleft()
            if c != root and roles[c] == "valve":
                continue                      # a valve closes its column: the bank lies beyond it
            for _, n, _, _ in neighbours(spec, c, (HYDRAULIC,), roles):
                if n not in f.depth and roles[n] in ("inline", "valve") and claim.get(n, (1 << 30,))[0] > \
                        f.depth[c] + 1:
                    f.depth[n] = f.depth[c] + 1
                    queue.append(n)
        for c, d in f.depth.items():
            if claim.get(c, (1 << 30,))[0] > d:
                claim[c] = (d, f)
        cols.append(f)
    for f in cols:                             # a member nearer another column is that column's
        f.depth = {c: d for c, d in f.depth.items() if claim[c][1] is f}
    for f in cols:
        queue = deque([f.root])
        while queue:
            c = queue.popleft()
            for _, n, _, _ in neighbours(spec, c, MOTION_DOMAINS):
                if roles[n] == "load" and n not in claim:
                    claim[n] = (0, f)
                    f.loads.append(n)
                    queue.append(n)
    rest = [c for c in comps if c not in claim and roles[c] != "signal"]
    for c in comps:                            # a signal block goes with what it drives or reads
        if roles[c] != "signal":
            continue
        hops, queue, target = {c: 0}, deque([c]), None
        while queue and target is None:
            s = queue.popleft()
            for _, n, _, _ in neighbours(spec, s, (SIGNAL,)):
                if n in hops:
                    continue
                hops[n] = hops[s] + 1
                if roles[n] != "signal":
                    target = n
                    break
                queue.append(n)
        owner = claim.get(target, (0, None))[1] if target else None
        if owner is not None:
            owner.signals.append((hops[target], c))
        else:
            rest.append(c)
    for f in cols:                             # the block that drives the valve nearest to it
        f.signals = [c for _, c in sorted(f.signals, key=lambda t: t[0])]
    return cols, rest


def pack(desired: dict, extent: dict) -> dict:
    """x centres as near the desired ones as their footprints allow, in the desired order."""
    order = sorted(desired, key=lambda c: desired[c])
    x, right = {}, None
    for c in order:
        lo, hi = extent[c]
        x[c] = desired[c] if right is None else max(desired[c], right + GAP_X - lo)
        right = x[c] + hi
    shift = sum(desired[c] - x[c] for c in order) / len(order) if order else 0.0
    return {c: v + shift for c, v in x.items()}


def place(spec, sketches, name_width, roles) -> dict[str, tuple[float, float]]:
    """Each component's centre. sketches[c] is its recorded symbol (box size and port anchors);
    name_width(c) the width its name takes beside the box; roles[c] its role()."""
    cols, rest = functions(spec, roles)
    extent = {c: (-s.w / 2, s.w / 2 + name_width(c)) for c, s in sketches.items()}

    def anchor_x(c, port):
        return sketches[c].anchor_x(port)

    has_valves = any(roles[f.root] == "valve" or any(roles[m] == "valve" for m in f.depth) for f in cols)
    has_cmd = any(f.signals for f in cols)
    inline_depth = max([d for f in cols for c, d in f.depth.items() if roles[c] == "inline"
                        and roles[f.root] == "actuator"] + [0])
    r_valve = 1 if has_valves else 0
    r_cmd = r_valve + 1 if has_cmd else r_valve
    r_act = r_cmd + 1 + inline_depth

    def row_of(f, c) -> int:
        if roles[c] == "valve":
            return r_valve
        if roles[f.root] == "actuator":
            return r_act - f.depth[c]
        return r_cmd + f.depth[c]             # a column without an actuator grows up from its valve

    # each column in its own frame: the actuator at 0, then downwards, each aligned under what it joins
    local = []
    for f in cols:
        rows: dict[int, dict] = {}
        xs = {f.root: 0.0}
        rows.setdefault(row_of(f, f.root), {})[f.root] = 0.0
        right = extent[f.root][1]
        for ld in f.loads:                       # the load beside the actuator, its rod or shaft joined
            xs[ld] = right + GAP_X - extent[ld][0]
            right = xs[ld] + extent[ld][1]
            rows[row_of(f, f.root)][ld] = xs[ld]
        members = sorted((c for c in f.depth if c != f.root), key=lambda c: -row_of(f, c))
        by_row: dict[int, list] = {}
        for c in members:
            by_row.setdefault(row_of(f, c), []).append(c)
        order = sorted(by_row, reverse=roles[f.root] == "actuator")
        for r in order:
            desired = {}
            for c in by_row[r]:
                pts = [xs[n] + anchor_x(n, pn) - anchor_x(c, own)
                       for own, n, pn, _ in neighbours(spec, c, (HYDRAULIC,)) if n in xs]
                desired[c] = sum(pts) / len(pts) if pts else 0.0
            got = pack(desired, extent)
            xs.update(got)
            rows.setdefault(r, {}).update(got)
        if f.signals:
            target = next((c for c in f.depth if roles[c] == "valve"), f.root)
            edge = xs[target] + extent[target][0] - 0.4
            cmd = {}
            for s in f.signals:                  # right to left from the valve's left end
                cmd[s] = edge - extent[s][1]
                edge = cmd[s] + extent[s][0] - GAP_X
            xs.update(cmd)
            rows.setdefault(r_cmd, {}).update(cmd)
        local.append(rows)

    # the columns side by side, each clear of the last in every row (a column is a band of its own);
    # a column whose members return to the power unit (a motor's reliefs) at the bank's right end,
    # where its returns meet the tank gallery without crossing another
    returns = [sum(1 for c in f.depth if c != f.root and _touches_power(spec, c, roles)) for f in cols]
    local = [rows for _, _, rows in sorted(zip(returns, range(len(local)), local))]
    right_edge = None
    pos_x: dict[str, float] = {}
    row_at: dict[str, int] = {}
    for rows in local:
        lo = min(x + extent[c][0] for cs in rows.values() for c, x in cs.items())
        need = 0.0 if right_edge is None else right_edge + 2 * GAP_X - lo
        for r, cs in rows.items():
            for c, x in cs.items():
                pos_x[c], row_at[c] = x + need, r
        right_edge = max(pos_x[c] + extent[c][1] for cs in rows.values() for c in cs)
    # the power unit along the bottom, each part under what it feeds (weighed by how few share its net)
    power = [c for c in rest if roles[c] != "signal" or _drives(spec, c, rest, roles)]
    side = [c for c in rest if c not in power]
    # a gallery (a net on two valves or more) is fed at its right end, where its feed meets no other
    ends = {}
    for net, ports in spec.nets.items():
        valves = [(c, p) for c, p in ports if roles[c] == "valve" and c in pos_x]
        if len(valves) >= 2:
            ends[net] = max(pos_x[c] + anchor_x(c, p) for c, p in valves) + 0.6
    for _ in range(3):                            # first under the columns, then beside each other
        desired = {}
        for c in power:
            pts = []
            for net, ports in spec.nets.items():
                own = [p for n, p in ports if n == c]
                if not own:
                    continue
                if net in ends:
                    pts.append((ends[net] - anchor_x(c, own[0]), 1.0))
                    continue
                pts += [(pos_x[n] + anchor_x(n, p) - anchor_x(c, own[0]), 1.0 / (len(ports) - 1))
                        for n, p in ports if n != c and n in pos_x]
            desired[c] = sum(x * w for x, w in pts) / sum(w for _, w in pts) if pts else \
                min(pos_x.values(), default=0.0) - 2.0
        for c, x in pack(desired, extent).items():
            pos_x[c], row_at[c] = x, 0
    # what belongs nowhere (a free signal block): a column of its own at the left
    left = min([pos_x[c] + extent[c][0] for c in pos_x] + [0.0]) - 2 * GAP_X
    top = max(row_at.values(), default=0)
    for k, c in enumerate(side):
        pos_x[c], row_at[c] = left - extent[c][1], top - k

    row_y = _row_y(row_at, sketches, spec, r_valve if has_valves else None)
    return {c: (pos_x[c], row_y[row_at[c]]) for c in pos_x}


def _touches_power(spec, comp, roles) -> bool:
    return any(comp in (c for c, _ in ports) and any(roles[c] == "power" for c, _ in ports)
               for ports in spec.nets.values())


def _drives(spec, comp, rest, roles) -> bool:
    """A free signal block that drives a power part (a flow source's profile) stands beside it."""
    return any(n in rest and roles[n] != "signal" for _, n, _, _ in neighbours(spec, comp, (SIGNAL,)))


def _row_y(row_at, sketches, spec, r_valve) -> dict[int, float]:
    rows = sorted(set(row_at.values()))
    height = {r: max(sketches[c].h for c in row_at if row_at[c] == r) for r in rows}
    trunks = sum(1 for ports in spec.nets.values() if len(ports) > 2)
    y, out = 0.0, {}
    for k, r in enumerate(rows):
        if k:
            prev = rows[k - 1]
            y += height[prev] / 2 + height[r] / 2 + GAP_Y + (TRUNK_ROOM * trunks if r == r_valve and prev == 0
                                                             else 0.0)
        out[r] = y
    return out
