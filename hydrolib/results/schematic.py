"""A circuit drawing generated from the netlist, in the spirit of an ISO 1219 schematic.

Every component draws its own symbol (its `symbol(pen)` hook, through the Pen below), placed in
columns by its distance from the supply through the nets. Its ports sit on its box's sides, named,
where the lines meet it; the lines run orthogonally between the symbols (schematic_route.py),
never through a symbol or a label: hydraulic lines solid, mechanical links thick grey, signals
dashed, a dot where a line branches. Every net is labelled, with the declared input or output it
carries in brackets (p1, p2, p3, s, u_ref).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Ellipse, FancyBboxPatch, Polygon, Rectangle

from ..component import HYDRAULIC, MECHANICAL, ROTARY, SIGNAL, hook
from ..jsonio import write_json
from .schematic_place import place, role
from .schematic_route import CELL, lay_out

STYLE = {HYDRAULIC: dict(color="tab:blue", lw=1.3, ls="-"), MECHANICAL: dict(color="0.45", lw=2.6, ls="-"),
         ROTARY: dict(color="tab:brown", lw=2.6, ls="-"),
         SIGNAL: dict(color="tab:green", lw=1.0, ls="--")}
PILOT = dict(ls=(0, (4, 2)), lw=1.0)   # a pilot or load-sense line: dashed, thinner (ISO 1219-1)
INCH = 0.5         # inches per drawing unit: labels' room is reckoned at this scale


class Sketch:
    """What a symbol drew, in its own frame (x right, y up, the box centred at the origin): the
    box's size, where each port meets it, and the shapes. The layout reads the first two, the
    figure draws the shapes."""

    def __init__(self):
        self.w, self.h = 1.0, 0.7
        self.anchors: dict = {}      # port -> (side, offset along the side from its middle)
        self.pilots: set = set()     # ports whose lines are pilot lines
        self.shapes: list = []

    def anchor_x(self, port) -> float:
        side, at = self.anchors.get(port, ("", 0.0))
        return {"left": -self.w / 2, "right": self.w / 2}.get(side, at if side else 0.0)


class Pen:
    """What a component's `symbol` draws with: shapes in its box, centred at the origin (a 1.0 ×
    0.7 box unless the symbol asks for another with `box`), and where its ports meet the box
    (`port`; a port not placed there goes on the side that faces its net). Components never see
    matplotlib: the pen records, the figure draws."""

    def __init__(self):
        self.sketch = Sketch()

    def box(self, w: float, h: float) -> None:
        self.sketch.w, self.sketch.h = w, h

    def port(self, name: str, side: str, at: float = 0.0, pilot: bool = False) -> None:
        """Port `name` meets the box's side ("top", "bottom", "left", "right") `at` drawing units
        from that side's middle (right or up positive); a pilot port's line is drawn dashed."""
        self.sketch.anchors[name] = (side, at)
        if pilot:
            self.sketch.pilots.add(name)

    def _add(self, *shape):
        self.sketch.shapes.append(shape)

    def circle(self, cx, cy, r, fill=False):
        self._add("circle", (cx, cy), r, fill)

    def ellipse(self, cx, cy, w, h):
        self._add("ellipse", (cx, cy), w, h)

    def rect(self, x0, y0, w, h, dashed=False):
        self._add("rect", (x0, y0), w, h, dashed)

    def poly(self, pts, fill=False):
        self._add("poly", list(pts), fill)

    def line(self, pts, width=1.2, dashed=False):
        self._add("path", list(pts), width, dashed)

    def arrow(self, start, end):
        self._add("arrow", start, end)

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
        self._add("text", (x, y), text, size)

    def block(self, label: str):
        """A rounded block with a label: signal blocks, and any part without a symbol of its own."""
        self._add("block", label)


def sketch_of(comp) -> Sketch:
    """What a component's `symbol(pen)` hook draws (its ISO 1219-1 symbol); a part without one
    draws as a block with its type's name."""
    pen = Pen()
    hook(comp, "symbol", lambda pen: _block(comp, pen))(pen)
    return pen.sketch


def _block(comp, pen) -> None:
    """A block with its type's name, tall enough that the ports on a side stand 0.2 apart (the
    controller's three inputs, each named)."""
    sides = [sum(1 for p in comp.ports if p.domain == SIGNAL and (p.role == "out") == out) for out in (False, True)]
    pen.box(1.0, max(0.7, round(0.2 * max(sides) + 0.3, 1)))
    pen.block(comp.type.replace("_", "\n"))


def draw_sketch(ax, sketch: Sketch, x: float, y: float) -> None:
    """A recorded symbol drawn at (x, y)."""
    k = dict(fill=False, lw=1.2, color="k", zorder=2)
    for kind, *a in sketch.shapes:
        if kind == "circle":
            ax.add_patch(Circle((x + a[0][0], y + a[0][1]), a[1], **{**k, "fill": a[2]}))
        elif kind == "ellipse":
            ax.add_patch(Ellipse((x + a[0][0], y + a[0][1]), a[1], a[2], **k))
        elif kind == "rect":
            ax.add_patch(Rectangle((x + a[0][0], y + a[0][1]), a[1], a[2], **k, ls="--" if a[3] else "-"))
        elif kind == "poly":
            ax.add_patch(Polygon([(x + px, y + py) for px, py in a[0]], closed=True, **{**k, "fill": a[1]}))
        elif kind == "path":
            xs, ys = zip(*[(x + px, y + py) for px, py in a[0]])
            ax.plot(xs, ys, color="k", lw=a[1], ls=(0, (3, 2)) if a[2] else "-", zorder=2)
        elif kind == "arrow":
            (x0, y0), (x1, y1) = a
            ax.annotate("", (x + x1, y + y1), (x + x0, y + y0), arrowprops=dict(arrowstyle="->", lw=1), zorder=2)
        elif kind == "text":
            ax.text(x + a[0][0], y + a[0][1], a[1], ha="center", va="center", fontsize=a[2], zorder=2)
        elif kind == "block":
            w, h = sketch.w, sketch.h
            ax.add_patch(FancyBboxPatch((x - w / 2 + 0.08, y - h / 2 + 0.13), w - 0.16, h - 0.26,
                                        boxstyle="round,pad=0.03", **k))
            ax.text(x, y, a[0], ha="center", va="center", fontsize=6, zorder=2)


def tags_of(spec) -> dict:
    """net -> the declared input or output it carries (its label's bracket)."""
    tags = {sig.ref: name for name, sig in spec.inputs.items()}
    for name, sig in spec.outputs.items():
        net = sig.ref.rsplit(".", 1)[0]
        if net in spec.nets:
            tags[net] = name
    return tags


def drawing(spec, tags=None):
    """The laid-out and routed schematic (schematic_route.Drawing) in drawing units, with the
    sketches it drew from (`Drawing.sketches`) and the layout's roles (`Drawing.roles`)."""
    tags = tags_of(spec) if tags is None else tags
    sketches = {c: sketch_of(x) for c, x in spec.components.items()}
    roles = {c: role(x) for c, x in spec.components.items()}
    pos = place(spec, sketches, lambda c: text_cells(c, True) * CELL + 0.1, roles)
    d = lay_out(spec, pos, sketches, roles, lambda net: net_label(net, tags), text_cells)
    d.sketches, d.roles = sketches, roles
    return d


NAME_PT, LABEL_PT, PORT_PT = 6.5, 5.5, 4.5   # font sizes: a component's name, a net's label, a port's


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


def schematic_figure(spec, path: Path, ranges: dict | None = None) -> Path:
    """The schematic as PNG at `path` (for print) and as SVG beside it (zoomable, its text
    selectable, each net a group titled with its name and, given `ranges` (net -> (min, max) in
    bar), its pressure range over the run). Returns the PNG's path."""
    import matplotlib
    from matplotlib.collections import LineCollection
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
        pilot = d.pilot.get(net, set())
        for dashed in (False, True):
            group = [[(a, b), (c, e)] for k, (a, b, c, e) in enumerate(segs) if (k in pilot) == dashed]
            if group:
                lc = LineCollection(group, colors=style["color"], linewidths=PILOT["lw"] if dashed else style["lw"],
                                    linestyles=PILOT["ls"] if dashed else style["ls"], capstyle="butt", zorder=1)
                lc.set_gid(f"net-{net}" + ("-pilot" if dashed else ""))
                ax.add_collection(lc)
        for jx, jy in d.junctions.get(net, []):
            ax.plot(jx, jy, "o", ms=3.2, color=style["color"], zorder=3, gid=f"dot-{net}")
        if net in d.labels:
            lx0, ly0, lx1, _ = d.labels[net]
            up = net in d.upright
            ax.text(lx1 - 0.03 if up else lx0 + 0.05, ly0 + 0.05 if up else ly0 + 0.02, net_label(net, tags),
                    fontsize=LABEL_PT, color=style["color"], fontweight="bold" if net in tags else "normal",
                    ha="right" if up else "left", va="bottom", rotation=90 if up else 0, zorder=4, gid=f"label-{net}")
    for name, (bx0, by0, bx1, by1) in d.boxes.items():
        draw_sketch(ax, d.sketches[name], (bx0 + bx1) / 2, (by0 + by1) / 2)
        nx0, ny0, nx1, ny1 = d.names[name]
        ax.text(nx0 + 0.05, (ny0 + ny1) / 2, name, ha="left", va="center", fontsize=NAME_PT, zorder=5)
    for (comp, port), (px, py) in d.ports.items():   # each port named where its line meets the box
        bx0, by0, bx1, by1 = d.boxes[comp]
        side = "left" if px <= bx0 + 1e-9 else "right" if px >= bx1 - 1e-9 else "top" if py >= by1 - 1e-9 \
            else "bottom"
        dx, dy, ha, va = {"left": (-0.03, 0.04, "right", "bottom"), "right": (0.03, 0.04, "left", "bottom"),
                          "top": (0.03, 0.03, "left", "bottom"), "bottom": (0.03, -0.03, "left", "top")}[side]
        ax.text(px + dx, py + dy, port, fontsize=PORT_PT, color="0.35", ha=ha, va=va, zorder=6)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.axis("off")
    handles = [Line2D([], [], **STYLE[k], label=k) for k in (HYDRAULIC, MECHANICAL, SIGNAL)]
    handles.append(Line2D([], [], color=STYLE[HYDRAULIC]["color"], label="pilot / load sense", **PILOT))
    ax.legend(handles=handles, loc="upper right", fontsize=6, frameon=False, ncol=4)
    ax.text(x0 + 0.2, y1 - 0.25, f"{spec.name}: generated from the netlist", fontsize=8, va="top")
    fig.savefig(path, dpi=150)
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": spec.name}):
        fig.savefig(path.with_suffix(".svg"))
    _title_nets(path.with_suffix(".svg"), spec, ranges or {})
    write_json(path.with_suffix(".json"), geometry(d))
    return path


def geometry(d) -> dict:
    """The drawing's geometry record (drawing units, y up), as schematic.json holds it: what a
    reviewer's tool or a test reads of where everything is drawn."""
    def rect(r):
        return [round(float(v), 4) for v in r]
    return {"crossings": d.crossings,
            "symbols": {c: {"box": rect(r), "name": rect(d.names[c]), "role": d.roles[c]} for c, r in d.boxes.items()},
            "ports": {f"{c}.{p}": rect(xy) for (c, p), xy in d.ports.items()},
            "nets": {n: {"segments": [rect(g) for g in segs],
                         "pilot": sorted(d.pilot.get(n, ())),
                         "junctions": [rect(j) for j in d.junctions.get(n, [])],
                         "label": rect(d.labels[n]) if n in d.labels else None}
                     for n, segs in d.segments.items()}}


def _title_nets(svg: Path, spec, ranges: dict) -> None:
    """Each net's group gets a <title> (what a browser shows on hover) and a class to style."""
    import xml.etree.ElementTree as ET
    ns = "http://www.w3.org/2000/svg"
    ET.register_namespace("", ns)
    ET.register_namespace("xlink", "http://www.w3.org/1999/xlink")
    tree = ET.parse(svg)
    for g in tree.getroot().iter(f"{{{ns}}}g"):
        kind, _, net = g.get("id", "").partition("-")
        net = net.removesuffix("-pilot")
        if kind in ("net", "label", "dot") and net in spec.nets:
            title = ET.Element(f"{{{ns}}}title")
            lo_hi = ranges.get(net)
            title.text = net + (f": {lo_hi[0]:.1f} to {lo_hi[1]:.1f} bar over the run" if lo_hi else "")
            g.insert(0, title)
            g.set("class", "net")
            g.set("data-net", net)
    tree.write(svg, xml_declaration=True, encoding="utf-8")
