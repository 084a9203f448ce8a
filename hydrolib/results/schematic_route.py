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

from ..component import HYDRAULIC, SIGNAL

CELL = 0.1
STUB = 2                        # a port's stub out of its box, in cells
BEND, CROSS = 3, 400             # costs of a bend and of crossing another net, against 1 a cell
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
    pilot: dict = field(default_factory=dict)       # net -> indices of its segments drawn as pilot lines
    trunk_cells: dict = field(default_factory=dict) # net -> the cells of its gallery under the bank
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


class Box:
    """A symbol's box, w × h drawing units centred on the cell (cx, cy); the cells whose centres
    lie in it are columns cx - half_w ... cx + half_w, rows cy - half_h ... cy + half_h."""

    def __init__(self, cx, cy, w, h):
        self.cx, self.cy, self.w, self.h = cx, cy, w, h
        self.left = self.right = int(w / 2 / CELL + 1e-9)
        self.down = self.up = int(h / 2 / CELL + 1e-9)

    def cells(self):
        return [(i, j) for i in range(self.cx - self.left, self.cx + self.right + 1)
                for j in range(self.cy - self.down, self.cy + self.up + 1)]

    def rect(self):
        x, y = self.cx * CELL, self.cy * CELL
        return (x - self.w / 2, y - self.h / 2, x + self.w / 2, y + self.h / 2)

    def slot(self, side, at) -> int:
        """The cell along a side where a port drawn `at` drawing units off the side's middle sits,
        clear of the corners (and of the name, at the lower right)."""
        k = int(round(at / CELL))
        if side in ("top", "bottom"):
            return self.cx + min(max(k, -self.left + 1), self.right - 1)
        return self.cy + min(max(k, -self.down + (3 if side == "right" else 1)), self.up - 1)


def _anchors(spec, boxes, sketches, roles) -> dict:
    """(side, slot) of every connected port: where its symbol declares it, else on the side that
    faces what its net joins (hydraulic: top or bottom; a signal input left, an output right; a
    moving part's port right of an actuator, left of a load), spread along that side."""
    out, free = {}, {}
    for net, ports in spec.nets.items():
        for comp, port in ports:
            b, sk = boxes[comp], sketches[comp]
            if port in sk.anchors:
                side, at = sk.anchors[port][:2]
                out[(comp, port)] = (side, b.slot(side, at))
                continue
            p = spec.components[comp].port(port)
            others = [boxes[c] for c, _ in ports if c != comp] or [b]
            mx = sum(o.cx for o in others) / len(others)
            my = sum(o.cy for o in others) / len(others)
            if p.domain == HYDRAULIC:
                side = "top" if my > b.cy else "bottom"
            elif p.domain == SIGNAL:
                side = "right" if p.role == "out" and roles[comp] == "signal" else "left"
            else:
                side = "left" if roles[comp] == "load" and mx < b.cx else "right"
            free.setdefault((comp, side), []).append((mx if side in ("top", "bottom") else -my, port))
    for (comp, side), plist in free.items():
        b = boxes[comp]
        taken = {s for (c, _), (sd, s) in out.items() if c == comp and sd == side}
        if side in ("top", "bottom"):
            lo, hi = b.cx - b.left + 1, b.cx + b.right - 1
        else:
            lo, hi = b.cy - b.down + (3 if side == "right" else 1), b.cy + b.up - 1
        for step in (3, 2, 1):                   # as far apart as the side has room for
            slots = [k for k in range(lo, hi + 1) if (k - lo) % step == 0 and all(abs(k - t) >= step for t in taken)]
            if len(slots) >= len(plist):
                break
        plist.sort()
        if side in ("left", "right"):
            slots = slots[::-1]                   # from the top down
        for k, (_, port) in enumerate(plist):
            idx = int(round((k + 0.5) * len(slots) / len(plist) - 0.5))
            out[(comp, port)] = (side, slots[min(max(idx, 0), len(slots) - 1)])
    return out


def _stub(side, slot, b: Box):
    """(cells of the stub, the terminal cell, the point on the box's edge) of a port."""
    x0, y0, x1, y1 = b.rect()
    if side == "left":
        cells = [(b.cx - b.left - k, slot) for k in range(1, STUB + 1)]
        edge = (x0, slot * CELL)
    elif side == "right":
        cells = [(b.cx + b.right + k, slot) for k in range(1, STUB + 1)]
        edge = (x1, slot * CELL)
    elif side == "top":
        cells = [(slot, b.cy + b.up + k) for k in range(1, STUB + 1)]
        edge = (slot * CELL, y1)
    else:
        cells = [(slot, b.cy - b.down - k) for k in range(1, STUB + 1)]
        edge = (slot * CELL, y0)
    return cells, cells[-1], edge


def lay_out(spec, pos: dict, sketches: dict, roles: dict, label_of, cells_of=len) -> Drawing:
    """The routed drawing of a circuit whose symbols stand at pos (drawing units), each drawn as
    its sketch (box size, port anchors); label_of(net) is a net's label and cells_of(text, name)
    how many cells wide it is drawn."""
    boxes = {c: Box(int(round(x / CELL)), int(round(y / CELL)), sketches[c].w, sketches[c].h)
             for c, (x, y) in pos.items()}
    xs = [v for b in boxes.values() for v in (b.cx - b.left, b.cx + b.right)]
    ys = [v for b in boxes.values() for v in (b.cy - b.down, b.cy + b.up)]
    grid = Grid(min(xs) - 30, min(ys) - 30, max(xs) - min(xs) + 90, max(ys) - min(ys) + 60)
    drawing = Drawing()
    for comp, b in boxes.items():
        grid.blocked.update(b.cells())
        drawing.boxes[comp] = b.rect()
        n = cells_of(comp, True)                  # the name beside the box, at its lower right
        x0, y0 = b.cx + b.right + 1, b.cy - b.down
        for i in range(x0, x0 + n + 1):
            for j in range(y0 - 1, y0 + 2):
                grid.blocked.add((i, j))
        drawing.names[comp] = ((x0 - 0.5) * CELL, (y0 - 1.5) * CELL, (x0 + n + 0.5) * CELL, (y0 + 1.5) * CELL)
    place = _anchors(spec, boxes, sketches, roles)
    terminals: dict = {}
    for net, ports in spec.nets.items():
        for comp, port in ports:
            side, slot = place[(comp, port)]
            cells, term, edge = _stub(side, slot, boxes[comp])
            for c in cells:
                grid.blocked.add(c)
                grid.owned[c] = net
            pilot = port in sketches[comp].pilots or 2 * sum(p in sketches[c].pilots for c, p in ports) > len(ports)
            terminals.setdefault(net, []).append((comp, port, term, cells, edge, side, pilot))
            drawing.ports[(comp, port)] = edge
    trunks = _trunks(spec, terminals, boxes, roles)
    for net, y in trunks.items():
        _trunk(grid, drawing, net, terminals[net], y, roles)
    order = sorted((n for n in terminals if n not in trunks), key=lambda n: _span([t[2] for t in terminals[n]]))
    for net in order:
        _route_net(grid, drawing, net, terminals[net])
    for net in trunks:
        _route_net(grid, drawing, net, [t for t in terminals[net] if not _on_trunk(t, roles)], tree_given=True)
    drawing.crossings = sum(1 for u in grid.use.values() if len(u) > 1)
    for net in list(trunks) + order:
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


def _on_trunk(term, roles) -> bool:
    """A port a valve bank's gallery joins: at the bottom of a valve."""
    return term[5] == "bottom" and roles[term[0]] == "valve"


def _trunks(spec, terminals, boxes, roles) -> dict:
    """The valve bank's galleries: a net that joins two or more valves at their bottoms runs as a
    straight line under the bank, the first gallery (by its leftmost port) nearest the valves."""
    nets = [n for n, ts in terminals.items() if sum(1 for t in ts if _on_trunk(t, roles)) >= 2]
    if not nets:
        return {}
    bottom = min(boxes[t[0]].cy - boxes[t[0]].down for n in nets for t in terminals[n] if _on_trunk(t, roles))
    # the gallery of the rightmost port in the first valve nearest the bank: ports drawn left to right
    # reach their galleries top to bottom, each gallery's right end free for its feed from below
    first = min((t for n in nets for t in terminals[n] if _on_trunk(t, roles)), key=lambda t: t[2][0])[0]
    at = {n: -max([t[2][0] for t in terminals[n] if t[0] == first] or [-1 << 30]) for n in nets}
    return {n: bottom - STUB - 3 - 3 * k for k, n in enumerate(sorted(nets, key=at.get))}


def _trunk(grid, drawing, net, terms, y, roles) -> None:
    segs = drawing.segments.setdefault(net, [])
    drops = [t for t in terms if _on_trunk(t, roles)]
    x0, x1 = min(t[2][0] for t in drops), max(t[2][0] for t in drops)
    line = [(i, y) for i in range(x0, x1 + 1)]
    grid.mark(line, net)
    segs.append((x0 * CELL, y * CELL, x1 * CELL, y * CELL))
    for comp, port, term, cells, edge, side, pilot in drops:
        path = [(term[0], j) for j in range(term[1], y - 1, -1)]
        grid.mark(path, net)
        segs.append((edge[0], edge[1], term[0] * CELL, y * CELL))
        drawing.pilot.setdefault(net, set()).add(len(segs) - 1) if pilot else None
        if x0 < term[0] < x1:
            drawing.junctions.setdefault(net, []).append((term[0] * CELL, y * CELL))
    drawing.trunk_cells[net] = set(line) | {(t[2][0], j) for t in drops for j in range(t[2][1], y - 1, -1)}


def _span(cells) -> int:
    return max(c[0] for c in cells) - min(c[0] for c in cells) + max(c[1] for c in cells) - min(c[1] for c in cells)


def _route_net(grid, drawing, net, terms, tree_given=False) -> None:
    """A net's tree: its first two ports joined (or the trunk drawn already), then each further
    port to the nearest point of what is drawn. A branch from a pilot port is a pilot line."""
    segs = drawing.segments.setdefault(net, [])
    pilots = drawing.pilot.setdefault(net, set())
    for comp, port, term, cells, edge, side, pilot in terms:   # the stubs, from the box edge out
        segs.append((edge[0], edge[1], term[0] * CELL, term[1] * CELL))
        if pilot:
            pilots.add(len(segs) - 1)
    tree: set = set(drawing.trunk_cells.get(net, ())) if tree_given else set()
    if not tree_given and len(terms) < 2:
        return
    terms = sorted(terms, key=lambda t: t[6])                   # main lines first, pilot branches last
    if tree_given:
        rest, first_targets = terms, None
    else:
        first = terms[0]
        others = sorted(terms[1:], key=lambda t: (t[6], abs(t[2][0] - first[2][0]) + abs(t[2][1] - first[2][1])))
        first_targets = {others[0][2]}
        rest = [first] + others[1:]
    ends = {t[2] for t in terms}
    for k, (comp, port, term, cells, edge, side, pilot) in enumerate(rest):
        to_first = first_targets is not None and k == 0
        path = route(grid, net, term, first_targets if to_first else tree or {term})
        if path is None:
            drawing.unrouted.append((net, f"{comp}.{port}"))
            tree.add(term)
            continue
        grid.mark(path, net)
        if not to_first and path[-1] not in ends and len(path) > 1:
            drawing.junctions.setdefault(net, []).append((path[-1][0] * CELL, path[-1][1] * CELL))
        tree |= set(path)
        pts = simplify(path)
        dashed = pilot or (to_first and others[0][6])
        for a, b in zip(pts, pts[1:]):
            segs.append((a[0] * CELL, a[1] * CELL, b[0] * CELL, b[1] * CELL))
            if dashed:
                pilots.add(len(segs) - 1)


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
