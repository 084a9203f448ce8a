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
    sources = [c for c, x in comps.items() if x.schematic_source] or list(comps)[:1]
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


class Pen:
    """What a component's `symbol` draws with: shapes in its W × H box, centred at the origin
    (x to the right, y up; the box spans ±0.5 by ±0.35). Components never see matplotlib."""

    def __init__(self, ax, x: float, y: float):
        self.ax, self.x, self.y = ax, x, y
        self.k = dict(fill=False, lw=1.2, color="k")

    def _at(self, pts):
        return [(self.x + px, self.y + py) for px, py in pts]

    def circle(self, cx, cy, r, fill=False):
        self.ax.add_patch(Circle((self.x + cx, self.y + cy), r, **{**self.k, "fill": fill}))

    def ellipse(self, cx, cy, w, h):
        self.ax.add_patch(Ellipse((self.x + cx, self.y + cy), w, h, **self.k))

    def rect(self, x0, y0, w, h):
        self.ax.add_patch(Rectangle((self.x + x0, self.y + y0), w, h, **self.k))

    def poly(self, pts, fill=False):
        self.ax.add_patch(Polygon(self._at(pts), closed=True, **{**self.k, "fill": fill}))

    def line(self, pts, width=1.2, dashed=False):
        xs, ys = zip(*self._at(pts))
        self.ax.plot(xs, ys, color="k", lw=width, ls="--" if dashed else "-")

    def arrow(self, start, end):
        (x0, y0), (x1, y1) = self._at([start, end])
        self.ax.annotate("", (x1, y1), (x0, y0), arrowprops=dict(arrowstyle="->", lw=1))

    def spring(self, start, end, turns=4):
        """A zigzag spring from start to end (a valve's spring, a mechanical spring)."""
        (x0, y0), (x1, y1) = start, end
        n = 2 * turns + 1
        t = np.linspace(0.0, 1.0, n + 1)
        dx, dy = x1 - x0, y1 - y0
        length = max(np.hypot(dx, dy), 1e-9)
        off = 0.06 * np.array([0] + [(-1) ** i for i in range(n - 1)] + [0])
        self.line([(x0 + dx * ti - dy / length * oi, y0 + dy * ti + dx / length * oi) for ti, oi in zip(t, off)],
                  width=0.9)

    def text(self, x, y, text, size=8):
        self.ax.text(self.x + x, self.y + y, text, ha="center", va="center", fontsize=size)

    def block(self, label: str):
        """A rounded block with a label: signal blocks, and any part without a symbol of its own."""
        self.ax.add_patch(FancyBboxPatch((self.x - 0.42, self.y - 0.22), 0.84, 0.44, boxstyle="round,pad=0.03",
                                         **self.k))
        self.text(0, 0, label, size=6)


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
        spec.components[name].symbol(Pen(ax, x, y))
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
