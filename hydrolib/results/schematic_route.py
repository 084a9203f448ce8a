"""Where the schematic's lines run: an orthogonal maze router on a grid (Lee 1961, searched as A*).

Every symbol's box, every component's name and every port's stub is an obstacle; a net's lines run
between them along the grid and never through one. A bend costs, crossing another net costs more,
and two nets never share a stretch of line or a corner, so what is joined can always be read. A net
of several ports is a tree: its first two ports joined, then each further port to the nearest point
of what is drawn. Net labels go last, where a free strip beside their own line has room.

Units: one grid cell is CELL drawing units (the symbols' box is W × H = 1.0 × 0.7 units).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from heapq import heappop, heappush

CELL = 0.1
BOX_W, BOX_H = 10, 8            # a symbol's box in cells (drawn 1.0 × 0.7, kept clear 1.0 × 0.8)
# its cells about its centre cell: columns cx - LEFT ... cx + RIGHT, rows cy - DOWN ... cy + UP
LEFT, DOWN = BOX_W // 2, BOX_H // 2
RIGHT, UP = BOX_W - LEFT - 1, BOX_H - DOWN - 1
STUB = 2                        # a port's stub out of its box, in cells
BEND, CROSS = 3, 12             # costs of a bend and of crossing another net, against 1 a cell
NEAR = 2                        # cost of a cell beside another net's parallel line
GAP = 3                         # a net's label stands at most this many cells off its line
HORIZONTAL, VERTICAL = 1, 2


@dataclass
class Drawing:
    """The routed schematic in drawing units: what the figure draws and the test measures."""
    boxes: dict = field(default_factory=dict)       # component -> (x0, y0, x1, y1)
    names: dict = field(default_factory=dict)       # component -> its name label's (x0, y0, x1, y1)
    ports: dict = field(default_factory=dict)       # (component, port) -> (x, y) where the line meets the box
    segments: dict = field(default_factory=dict)    # net -> [(x0, y0, x1, y1), ...]
    junctions: dict = field(default_factory=dict)   # net -> [(x, y), ...]
    labels: dict = field(default_factory=dict)      # net -> (x0, y0, x1, y1) of its label
    upright: set = field(default_factory=set)       # nets whose label runs up a vertical line
    unrouted: list = field(default_factory=list)    # (net, port) a route was not found for
    crossings: int = 0


class Grid:
    def __init__(self, x0, y0, w, h):
        self.x0, self.y0, self.w, self.h = x0, y0, w, h
        self.blocked: set = set()          # cells no line may enter
        self.owned: dict = {}              # cell -> the net allowed in a blocked cell (its stub)
        self.use: dict = {}                # cell -> {net: direction bits}

    def inside(self, c) -> bool:
        return self.x0 <= c[0] < self.x0 + self.w and self.y0 <= c[1] < self.y0 + self.h

    def free_for(self, c, net) -> bool:
        return self.inside(c) and (c not in self.blocked or self.owned.get(c) == net)

    def others(self, c, net) -> int:
        """Direction bits other nets use in cell c."""
        bits = 0
        for n, b in self.use.get(c, {}).items():
            if n != net:
                bits |= b
        return bits

    def mark(self, path, net) -> None:
        for a, b in zip(path, path[1:]):
            d = HORIZONTAL if a[1] == b[1] else VERTICAL
            for c in (a, b):
                u = self.use.setdefault(c, {})
                u[net] = u.get(net, 0) | d


def route(grid: Grid, net, start, targets: set):
    """Cheapest orthogonal path from start to any target cell, or None. A cell another net crosses
    is passed straight through (no turn, no end there); a cell another net runs along in the same
    direction is never entered."""
    if start in targets:
        return [start]
    tx0, tx1 = min(t[0] for t in targets), max(t[0] for t in targets)
    ty0, ty1 = min(t[1] for t in targets), max(t[1] for t in targets)

    def h(c):
        return max(tx0 - c[0], 0, c[0] - tx1) + max(ty0 - c[1], 0, c[1] - ty1)

    best = {(start, 0): 0}
    came = {}
    heap = [(h(start), 0, start, 0)]
    while heap:
        _, g, c, d = heappop(heap)
        if g > best.get((c, d), 1 << 60):
            continue
        if c in targets and not grid.others(c, net):
            path, key = [c], (c, d)
            while key in came:
                key = came[key]
                path.append(key[0])
            return path[::-1]
        crossing = grid.others(c, net)
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            n = (c[0] + dx, c[1] + dy)
            nd = HORIZONTAL if dy == 0 else VERTICAL
            if crossing and nd != d:
                continue                          # no turn where another net crosses
            if not grid.free_for(n, net) or grid.others(n, net) & nd:
                continue                          # an obstacle, or another net along this way
            side = ((n[0], n[1] + 1), (n[0], n[1] - 1)) if nd == HORIZONTAL else ((n[0] + 1, n[1]), (n[0] - 1, n[1]))
            near = sum(1 for m in side if grid.others(m, net) & nd)   # hugging another line leaves no room
            step = 1 + (BEND if d and nd != d else 0) + (CROSS if grid.others(n, net) else 0) + NEAR * near
            key = (n, nd)
            if g + step < best.get(key, 1 << 60):
                best[key] = g + step
                came[key] = (c, d)
                heappush(heap, (g + step + h(n), g + step, n, nd))
    return None


def simplify(path) -> list:
    """The corner points of a grid path (straight runs merged)."""
    if len(path) < 3:
        return list(path)
    out = [path[0]]
    for a, b, c in zip(path, path[1:], path[2:]):
        if (b[0] - a[0], b[1] - a[1]) != (c[0] - b[0], c[1] - b[1]):
            out.append(b)
    return out + [path[-1]]


def _sides(spec, centre, ports_of) -> dict:
    """Each component's connected ports on the side of its box that faces what the port's net
    joins: left or right by where the others lie, top where they lie above (the bottom carries the
    component's name); then spread along that side, ordered by where their partners are."""
    out = {}
    for comp, ports in ports_of.items():
        cx, cy = centre[comp]
        side_of = {}
        for port, net in ports:
            others = [centre[c] for c, _ in spec.nets[net] if c != comp] or [(cx + 1, cy)]
            dx = sum(o[0] for o in others) / len(others) - cx
            dy = sum(o[1] for o in others) / len(others) - cy
            side = "top" if dy > 2 * abs(dx) else ("left" if dx < 0 else "right")
            side_of[port] = (side, dy if side != "top" else dx)
        side_rows = [cy + UP - 1 - k for k in range(UP + DOWN - 1)]   # a row clear of each corner
        slots = {"left": side_rows, "right": side_rows,
                 "top": [cx - 3, cx, cx + 3]}     # three on top: their names need the width
        by_side = {s: sorted((p for p in side_of if side_of[p][0] == s), key=lambda p: -side_of[p][1]
                   if s != "top" else side_of[p][1]) for s in slots}
        for s in ("left", "right", "top"):          # a crowded side spills over to the next
            while len(by_side[s]) > len(slots[s]):
                nxt = {"left": "top", "top": "right", "right": "left"}[s]
                by_side[nxt].append(by_side[s].pop())
        for s, plist in by_side.items():
            n = len(plist)
            for k, p in enumerate(plist):
                idx = int(round((k + 0.5) * len(slots[s]) / n - 0.5)) if n else 0
                out[(comp, p)] = (s, slots[s][min(max(idx, 0), len(slots[s]) - 1)])
    return out


def _stub(side, slot, cx, cy):
    """(cells of the stub, the terminal cell, the point on the box's edge) of a port."""
    if side == "left":
        cells = [(cx - LEFT - k, slot) for k in range(1, STUB + 1)]
        edge = ((cx - LEFT - 0.5) * CELL, slot * CELL)
    elif side == "right":
        cells = [(cx + RIGHT + k, slot) for k in range(1, STUB + 1)]
        edge = ((cx + RIGHT + 0.5) * CELL, slot * CELL)
    else:
        cells = [(slot, cy + UP + k) for k in range(1, STUB + 1)]
        edge = (slot * CELL, (cy + UP + 0.5) * CELL)
    return cells, cells[-1], edge


def lay_out(spec, pos: dict, label_of, cells_of=len) -> Drawing:
    """The routed drawing of a circuit whose symbols stand at pos (drawing units); label_of(net)
    is a net's label and cells_of(text) how many cells wide it is drawn."""
    centre = {c: (int(round(x / CELL)), int(round(y / CELL))) for c, (x, y) in pos.items()}
    xs, ys = [c[0] for c in centre.values()], [c[1] for c in centre.values()]
    grid = Grid(min(xs) - 30, min(ys) - 20, max(xs) - min(xs) + 60, max(ys) - min(ys) + 40)
    drawing = Drawing()
    for comp, (cx, cy) in centre.items():
        for i in range(cx - LEFT, cx + RIGHT + 1):
            for j in range(cy - DOWN, cy + UP + 1):
                grid.blocked.add((i, j))
        drawing.boxes[comp] = ((cx - LEFT - 0.5) * CELL, (cy - DOWN - 0.5) * CELL, (cx + RIGHT + 0.5) * CELL,
                               (cy + UP + 0.5) * CELL)
        half = cells_of(comp, True) // 2 + 1
        for i in range(cx - half, cx + half + 1):
            for j in range(cy - DOWN - 3, cy - DOWN):   # the name: three rows under the box
                grid.blocked.add((i, j))
        drawing.names[comp] = ((cx - half - 0.5) * CELL, (cy - DOWN - 3.5) * CELL, (cx + half + 0.5) * CELL,
                               (cy - DOWN - 0.5) * CELL)
    ports_of: dict = {}
    for net, ports in spec.nets.items():
        for c, p in ports:
            ports_of.setdefault(c, []).append((p, net))
    place = _sides(spec, centre, ports_of)
    terminals: dict = {}
    for (comp, port), (side, slot) in place.items():
        net = next(n for p, n in ports_of[comp] if p == port)
        cells, term, edge = _stub(side, slot, *centre[comp])
        for c in cells:
            grid.blocked.add(c)
            grid.owned[c] = net
        terminals.setdefault(net, []).append((comp, port, term, cells, edge))
        drawing.ports[(comp, port)] = edge
    order = sorted(terminals, key=lambda n: _span([t[2] for t in terminals[n]]))
    for net in order:
        _route_net(grid, drawing, net, terminals[net])
    drawing.crossings = sum(1 for u in grid.use.values() if len(u) > 1)
    for net in order:
        text = label_of(net)
        spot = _label_spot(grid, drawing.segments.get(net, []), cells_of(text, False))
        if spot:
            (i0, j0), (i1, j1) = spot
            for i in range(i0, i1 + 1):
                for j in range(j0, j1 + 1):
                    grid.blocked.add((i, j))
            drawing.labels[net] = ((i0 - 0.5) * CELL, (j0 - 0.5) * CELL, (i1 + 0.5) * CELL, (j1 + 0.5) * CELL)
            if j1 - j0 > i1 - i0:
                drawing.upright.add(net)
    return drawing


def _span(cells) -> int:
    return max(c[0] for c in cells) - min(c[0] for c in cells) + max(c[1] for c in cells) - min(c[1] for c in cells)


def _route_net(grid, drawing, net, terms) -> None:
    segs = drawing.segments.setdefault(net, [])
    for comp, port, term, cells, edge in terms:   # the stubs, from the box edge out
        segs.append((edge[0], edge[1], term[0] * CELL, term[1] * CELL))
    if len(terms) < 2:
        return
    tree: set = set()
    first = terms[0]
    rest = sorted(terms[1:], key=lambda t: abs(t[2][0] - first[2][0]) + abs(t[2][1] - first[2][1]))
    tree_targets = {rest[0][2]}
    for k, (comp, port, term, cells, edge) in enumerate([first] + rest[1:]):
        path = route(grid, net, term, tree_targets if k == 0 else tree)
        if path is None:
            drawing.unrouted.append((net, f"{comp}.{port}"))
            continue
        grid.mark(path, net)
        if k > 0 and path[-1] not in {t[2] for t in terms}:
            drawing.junctions.setdefault(net, []).append((path[-1][0] * CELL, path[-1][1] * CELL))
        tree |= set(path)
        pts = simplify(path)
        segs += [(a[0] * CELL, a[1] * CELL, b[0] * CELL, b[1] * CELL) for a, b in zip(pts, pts[1:])]


def _label_spot(grid, segs, n_chars):
    """Cells (lower left, upper right) of a free strip for the label, beside a straight run of the
    net's own line (above or below a horizontal run, right or left of a vertical one, up to GAP
    cells off), the cheapest by its distance from the run's middle; None if there is none."""
    w = n_chars + 1
    best = None
    for x0, y0, x1, y1 in segs:
        a = (int(round(min(x0, x1) / CELL)), int(round(min(y0, y1) / CELL)))
        b = (int(round(max(x0, x1) / CELL)), int(round(max(y0, y1) / CELL)))
        if a[1] == b[1]:                                   # horizontal: the strip above, or below
            mid = (a[0] + b[0]) // 2
            for i0 in range(a[0] - w + 1, b[0] + 1):
                for gap in range(GAP):
                    for j0, side in ((a[1] + 1 + gap, 0), (a[1] - 2 - gap, 1)):
                        cost = abs(i0 + w // 2 - mid) + 3 * gap + side
                        if (best is None or cost < best[0]) and _free(grid, ((i0, j0), (i0 + w - 1, j0 + 1))):
                            best = (cost, ((i0, j0), (i0 + w - 1, j0 + 1)))
        if a[0] == b[0]:                                   # vertical: the strip right, or left
            mid = (a[1] + b[1]) // 2
            for j0 in range(a[1] - 1, b[1] + 1):
                for gap in range(GAP):
                    for i0, side in ((a[0] + 1 + gap, 0), (a[0] - w - gap, 1)):
                        cost = 2 + abs(j0 - mid) + 3 * gap + side
                        if (best is None or cost < best[0]) and _free(grid, ((i0, j0), (i0 + w - 1, j0 + 1))):
                            best = (cost, ((i0, j0), (i0 + w - 1, j0 + 1)))
            for j0 in range(a[1], b[1] - w + 2):           # or along it, turned upright
                for gap in range(GAP):
                    for i0, side in ((a[0] + 1 + gap, 0), (a[0] - 2 - gap, 1)):
                        cost = 8 + abs(j0 + w // 2 - mid) + 3 * gap + side
                        if (best is None or cost < best[0]) and _free(grid, ((i0, j0), (i0 + 1, j0 + w - 1))):
                            best = (cost, ((i0, j0), (i0 + 1, j0 + w - 1)))
    return best[1] if best else None


def _free(grid, spot) -> bool:
    (i0, j0), (i1, j1) = spot
    return all(grid.inside((i, j)) and (i, j) not in grid.blocked and (i, j) not in grid.use
               for i in range(i0, i1 + 1) for j in range(j0, j1 + 1))
