"""A circuit drawing generated from the netlist, in the spirit of an ISO 1219 schematic.

Every component draws its own symbol (`Component.symbol`, through the Pen below), placed in
columns by its distance from the supply through the nets. Its ports sit on its box's sides, named,
where the lines meet it; the lines run orthogonally between the symbols (schematic_route.py),
never through a symbol or a label: hydraulic lines solid, mechanical links thick grey, signals
dashed, a dot where a line branches. Every net is labelled, with the declared input or output it
carries in brackets (p1, p2, p3, s, u_ref).
"""
from __future__ import annotations

from collections import deque
from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Ellipse, FancyBboxPatch, Polygon, Rectangle

from ..component import HYDRAULIC, MECHANICAL, ROTARY, SIGNAL
from .schematic_route import CELL, lay_out

STYLE = {HYDRAULIC: dict(color="tab:blue", lw=1.3, ls="-"), MECHANICAL: dict(color="0.45", lw=2.6, ls="-"),
         ROTARY: dict(color="tab:brown", lw=2.6, ls="-"),
         SIGNAL: dict(color="tab:green", lw=1.0, ls="--")}
PITCH_X, PITCH_Y = 3.0, 2.4   # between symbols: room for the lines to run between them
MAX_ROWS = 4       # symbols per column before it wraps
INCH = 0.5         # inches per drawing unit: labels' room is reckoned at this scale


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
    by_depth: dict = {}
    for c in sorted(depth, key=lambda c: (depth[c], list(comps).index(c))):
        by_depth.setdefault(depth[c], []).append(c)
    pos, column = {}, 0
    for d in sorted(by_depth):     # a crowded column wraps into the next, so the drawing stays wide
        for k, c in enumerate(by_depth[d]):
            pos[c] = (PITCH_X * (column + k // MAX_ROWS), -PITCH_Y * (k % MAX_ROWS))
        column += (len(by_depth[d]) - 1) // MAX_ROWS + 1
    top = max(y for _, y in pos.values()) + PITCH_Y if pos else 0.0
    for i, c in enumerate(signal_only):
        pos[c] = (PITCH_X * i, top)
    return pos


class Pen:
    """What a component's `symbol` draws with: shapes in its 1.0 × 0.7 box, centred at the origin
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


def tags_of(spec) -> dict:
    """net -> the declared input or output it carries (its label's bracket)."""
    tags = {sig.ref: name for name, sig in spec.inputs.items()}
    for name, sig in spec.outputs.items():
        net = sig.ref.rsplit(".", 1)[0]
        if net in spec.nets:
            tags[net] = name
    return tags


def drawing(spec, tags=None):
    """The routed schematic (schematic_route.Drawing) in drawing units."""
    tags = tags_of(spec) if tags is None else tags
    return lay_out(spec, layout(spec), lambda net: net_label(net, tags), text_cells)


NAME_PT, LABEL_PT = 6.5, 5.5   # font sizes of a component's name and of a net's label


def text_cells(text: str, name: bool) -> int:
    """Grid cells a text spans when drawn (a component's name, or a net's label in bold), from the
    font's own metrics: the router keeps that much room clear."""
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import TextToPath
    prop = FontProperties(size=NAME_PT if name else LABEL_PT, weight="normal" if name else "bold")
    width_pt = TextToPath().get_text_width_height_descent(text, prop, ismath=False)[0]
    return int(width_pt / (72.0 * INCH * CELL)) + 2


def net_label(net, tags) -> str:
    return f"{net}" + (f" [{tags[net]}]" if net in tags else "")


def schematic_figure(spec, path: Path) -> Path:
    from matplotlib.figure import Figure
    tags = tags_of(spec)
    d = drawing(spec, tags)
    rects = [*d.boxes.values(), *d.names.values(), *d.labels.values()]
    lines = [g for segs in d.segments.values() for g in segs]
    xs = [v for r in rects for v in (r[0], r[2])] + [v for g in lines for v in (g[0], g[2])]
    ys = [v for r in rects for v in (r[1], r[3])] + [v for g in lines for v in (g[1], g[3])]
    x0, x1, y0, y1 = min(xs) - 0.6, max(xs) + 0.6, min(ys) - 0.4, max(ys) + 1.0
    fig = Figure(figsize=((x1 - x0) * INCH, (y1 - y0) * INCH))
    ax = fig.add_axes((0, 0, 1, 1))
    for net, segs in d.segments.items():
        comp, port = spec.nets[net][0]
        style = STYLE[spec.components[comp].port(port).domain]
        for sx0, sy0, sx1, sy1 in segs:
            ax.plot([sx0, sx1], [sy0, sy1], solid_capstyle="butt", zorder=1, **style)
        for jx, jy in d.junctions.get(net, []):
            ax.plot(jx, jy, "o", ms=3.0, color=style["color"], zorder=3)
        if net in d.labels:
            lx0, ly0, lx1, _ = d.labels[net]
            up = net in d.upright
            ax.text(lx1 - 0.03 if up else lx0 + 0.05, ly0 + 0.05 if up else ly0 + 0.02, net_label(net, tags),
                    fontsize=LABEL_PT, color=style["color"], fontweight="bold" if net in tags else "normal",
                    ha="right" if up else "left", va="bottom", rotation=90 if up else 0, zorder=4)
    for name, (bx0, by0, bx1, by1) in d.boxes.items():
        x, y = (bx0 + bx1) / 2, (by0 + by1) / 2
        spec.components[name].symbol(Pen(ax, x, y))
        nx0, ny0, nx1, ny1 = d.names[name]
        ax.text((nx0 + nx1) / 2, ny1 - 0.03, name, ha="center", va="top", fontsize=NAME_PT, zorder=5)
    for (comp, port), (px, py) in d.ports.items():   # each port named where its line meets the box
        bx0, by0, bx1, by1 = d.boxes[comp]
        ha = "left" if px <= bx0 + 1e-9 else ("right" if px >= bx1 - 1e-9 else "center")
        dx = 0.03 if ha == "left" else (-0.03 if ha == "right" else 0.0)
        va = "top" if py >= by1 - 1e-9 else "center"
        ax.text(px + dx, py - (0.03 if va == "top" else 0.0), port, fontsize=3.8, color="0.35", ha=ha, va=va, zorder=6)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.axis("off")
    handles = [Line2D([], [], **STYLE[k], label=k) for k in (HYDRAULIC, MECHANICAL, SIGNAL)]
    ax.legend(handles=handles, loc="upper right", fontsize=6, frameon=False, ncol=3)
    ax.text(x0 + 0.2, y1 - 0.25, f"{spec.name}: generated from the netlist", fontsize=8, va="top")
    fig.savefig(path, dpi=150)
    return path
