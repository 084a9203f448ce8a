"""A circuit drawing generated from the netlist, in the spirit of an ISO 1219 schematic.

Every component gets a symbol (pump, tank, valve envelopes, cylinder, ...), placed in columns by
its distance from the supply through the nets; every net is a junction wired to its ports:
hydraulic lines solid, mechanical links thick grey, signals dashed. Nets that carry a declared
input or output are labelled with its name (p1, p2, p3, s, u_ref).
"""
from __future__ import annotations

from collections import deque
from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Ellipse, FancyBboxPatch, Polygon, Rectangle

from .component import HYDRAULIC, MECHANICAL, ROTARY, SIGNAL
from .plots import subplots

STYLE = {HYDRAULIC: dict(color="tab:blue", lw=1.3, ls="-"), MECHANICAL: dict(color="0.45", lw=2.6, ls="-"),
         ROTARY: dict(color="tab:brown", lw=2.6, ls="-"),
         SIGNAL: dict(color="tab:green", lw=1.0, ls="--")}
W, H = 1.0, 0.7    # symbol box


def layout(spec) -> dict[str, tuple[float, float]]:
    """Column = hops from the supply side through hydraulic/mechanical nets; signals on top."""
    comps = spec.components
    neighbours = {c: set() for c in comps}
    for ports in spec.nets.values():
        names = {c for c, p in ports if comps[c].port(p).domain != SIGNAL}
        for c in names:
            neighbours[c] |= names - {c}
    sources = [c for c, x in comps.items() if x.type in ("supply", "pressure_source", "flow_source")] or list(comps)[:1]
    depth = {c: 0 for c in sources}
    queue = deque(sources)
    while queue:
        c = queue.popleft()
        for n in sorted(neighbours[c]):
            if n not in depth:
                depth[n] = depth[c] + 1
                queue.append(n)
    signal_only = [c for c in comps if c not in depth]
    pos, rows = {}, {}
    for c in sorted(depth, key=lambda c: (depth[c], list(comps).index(c))):
        k = rows.setdefault(depth[c], 0)
        rows[depth[c]] += 1
        pos[c] = (2.4 * depth[c], -1.7 * k)
    top = max(y for _, y in pos.values()) + 2.0 if pos else 0.0
    for i, c in enumerate(signal_only):
        pos[c] = (2.4 * i, top)
    return pos


def _symbol(ax, kind, x, y):
    """The component's symbol in a W × H box centred at (x, y)."""
    k = dict(fill=False, lw=1.2, color="k")
    if kind == "supply":   # pump: circle with a filled triangle
        ax.add_patch(Circle((x, y), 0.3, **k))
        ax.add_patch(Polygon([(x - 0.13, y + 0.1), (x + 0.13, y + 0.1), (x, y + 0.3)], closed=True, color="k"))
    elif kind == "tank":
        ax.plot([x - 0.35, x - 0.35, x + 0.35, x + 0.35], [y + 0.2, y - 0.2, y - 0.2, y + 0.2], color="k", lw=1.2)
    elif kind in ("pressure_source", "flow_source", "motion_source"):
        ax.add_patch(Circle((x, y), 0.3, **k))
        ax.text(x, y, {"pressure_source": "p", "flow_source": "Q", "motion_source": "s(t)"}[kind],
                ha="center", va="center", fontsize=8)
    elif kind == "volume":
        ax.add_patch(Ellipse((x, y), 0.45, 0.6, **k))
    elif kind == "line":
        ax.plot([x - 0.45, x + 0.45], [y + 0.06, y + 0.06], color="k", lw=1.2)
        ax.plot([x - 0.45, x + 0.45], [y - 0.06, y - 0.06], color="k", lw=1.2)
    elif kind == "orifice":
        t = np.linspace(-0.25, 0.25, 20)
        ax.plot(x - 0.08 + 0.5 * t ** 2, y + t, color="k")
        ax.plot(x + 0.08 - 0.5 * t ** 2, y + t, color="k")
    elif kind == "check_valve":
        ax.add_patch(Circle((x, y + 0.05), 0.12, **k))
        ax.plot([x - 0.2, x, x + 0.2], [y + 0.25, y - 0.12, y + 0.25], color="k", lw=1.2)
    elif kind == "counterbalance_valve":   # valve envelope with an arrow, a check, a dashed pilot
        ax.add_patch(Rectangle((x - 0.4, y - 0.3), 0.8, 0.6, **k))
        ax.annotate("", (x + 0.1, y + 0.22), (x - 0.25, y - 0.22), arrowprops=dict(arrowstyle="->", lw=1))
        ax.add_patch(Circle((x + 0.22, y - 0.12), 0.07, **k))
        ax.plot([x + 0.4, x + 0.55], [y, y], "k--", lw=0.8)
    elif kind == "directional_valve":      # 4/3 valve: three envelopes, arrows in the outer two
        for i in (-1, 0, 1):
            ax.add_patch(Rectangle((x - 0.15 + 0.3 * i - 0.15, y - 0.25), 0.3, 0.5, **k))
        for dx, sgn in ((-0.3, 1), (0.3, -1)):
            ax.annotate("", (x + dx + 0.08 * sgn, y + 0.18), (x + dx - 0.08 * sgn, y - 0.18),
                        arrowprops=dict(arrowstyle="->", lw=0.9))
        ax.plot([x - 0.05, x + 0.05], [y + 0.1, y + 0.1], "k", lw=1)
        ax.plot([x - 0.05, x + 0.05], [y - 0.1, y - 0.1], "k", lw=1)
    elif kind == "cylinder":
        ax.add_patch(Rectangle((x - 0.45, y - 0.2), 0.7, 0.4, **k))
        ax.plot([x - 0.1, x - 0.1], [y - 0.2, y + 0.2], color="k", lw=2)
        ax.plot([x - 0.1, x + 0.5], [y, y], color="k", lw=2)
    elif kind == "boom":
        ax.add_patch(Polygon([(x - 0.4, y - 0.3), (x - 0.25, y - 0.3), (x - 0.325, y - 0.15)], closed=True, **k))
        ax.plot([x - 0.325, x + 0.45], [y - 0.15, y + 0.3], color="k", lw=2.5)
    elif kind == "mass":
        ax.add_patch(Rectangle((x - 0.25, y - 0.25), 0.5, 0.5, **k))
        ax.text(x, y, "m", ha="center", va="center", fontsize=9)
    else:   # signals and anything new: a block with its type
        ax.add_patch(FancyBboxPatch((x - 0.42, y - 0.22), 0.84, 0.44, boxstyle="round,pad=0.03", **k))
        ax.text(x, y, kind.replace("_", "\n"), ha="center", va="center", fontsize=6)


def schematic_figure(spec, path: Path) -> Path:
    pos = layout(spec)
    labels = {sig.ref: name for name, sig in {**spec.inputs}.items()}
    for name, sig in spec.outputs.items():
        net = sig.ref.rsplit(".", 1)[0]
        if net in spec.nets:
            labels[net] = name
    xs, ys = zip(*pos.values())
    fig, ax = subplots(figsize=(max(6.0, 1.15 * (max(xs) - min(xs) + 3)), max(4.0, 1.0 * (max(ys) - min(ys) + 3))))
    seen: dict[frozenset, int] = {}
    for net, ports in spec.nets.items():
        comps = [c for c, _ in ports]
        domain = spec.components[comps[0]].port(ports[0][1]).domain
        pts = np.array([pos[c] for c in comps])
        k = seen.setdefault(frozenset(comps), 0)
        seen[frozenset(comps)] += 1   # nets between the same components: junctions side by side
        j = pts.mean(axis=0) + np.array([0.0, 0.55 if len(set(comps)) == 1 else -0.45 * k])
        for cx, cy in pts:
            ax.plot([cx, j[0]], [cy, j[1]], zorder=0.5, **STYLE[domain])
        ax.plot(*j, "o", ms=3.5, color=STYLE[domain]["color"], zorder=3)
        tag = labels.get(net)
        ax.text(j[0] + 0.08, j[1] + 0.1, f"{net}" + (f"  [{tag}]" if tag else ""), fontsize=6.5,
                color=STYLE[domain]["color"], fontweight="bold" if tag else "normal", zorder=4)
    for name, (x, y) in pos.items():
        ax.add_patch(Rectangle((x - W / 2, y - H / 2), W, H, color="w", zorder=0.8))
        _symbol(ax, spec.components[name].type, x, y)
        ax.text(x, y - H / 2 - 0.12, name, ha="center", va="top", fontsize=7.5, zorder=5)
    ax.set_xlim(min(xs) - 1.2, max(xs) + 1.6)
    ax.set_ylim(min(ys) - 1.2, max(ys) + 1.2)
    ax.set_aspect("equal")
    ax.axis("off")
    handles = [Line2D([], [], **STYLE[d], label=d) for d in (HYDRAULIC, MECHANICAL, SIGNAL)]
    ax.legend(handles=handles, loc="lower right", fontsize=7, frameon=False)
    ax.set_title(f"{spec.name}: generated from the netlist", fontsize=10)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    return path
