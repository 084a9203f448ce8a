"""The schematic of every bundled circuit, measured on its geometry (issue 25): each component its
own symbol in its own box, every port where a line meets the box and named, every net routed and
labelled, and no line through a symbol, a component's name or a label. Then the drawings in
headless Chromium."""
import json
import re
import shutil
import subprocess

import numpy as np
import pytest

from hydrolib.read.circuit import load_circuit
from hydrolib.component import SIGNAL
from hydrolib.results.schematic import drawing, schematic_figure

from .conftest import CIRCUITS

BUNDLED = sorted(p.stem for p in CIRCUITS.glob("*.yaml"))
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def through(seg, rect) -> bool:
    """An axis-parallel segment passes through the open rectangle (touching its edge does not)."""
    x0, y0, x1, y1 = seg
    rx0, ry0, rx1, ry1 = rect
    lo_x, hi_x, lo_y, hi_y = min(x0, x1), max(x0, x1), min(y0, y1), max(y0, y1)
    if lo_y == hi_y:
        return ry0 < lo_y < ry1 and lo_x < rx1 and hi_x > rx0
    return rx0 < lo_x < rx1 and lo_y < ry1 and hi_y > ry0


def test_the_geometry_check_finds_a_line_through_a_box():
    box = (0.0, 0.0, 1.0, 1.0)
    assert through((-1.0, 0.5, 2.0, 0.5), box) and through((0.5, -1.0, 0.5, 0.2), box)
    assert not through((-1.0, 0.5, 0.0, 0.5), box)          # a stub ending on the edge
    assert not through((-1.0, 1.0, 2.0, 1.0), box)          # along the edge


@pytest.mark.parametrize("name", BUNDLED)
def test_no_line_runs_through_a_symbol_or_a_label(name):
    spec = load_circuit(CIRCUITS / f"{name}.yaml")
    d = drawing(spec)
    assert d.unrouted == []
    assert set(d.boxes) == set(spec.components)
    for comp in spec.components.values():      # its own symbol, or a block for a signal block
        own = hasattr(type(comp), "symbol")
        assert own or all(p.domain == SIGNAL for p in comp.ports) or comp.type == "fluid", comp.type
    assert {(c, p) for ports in spec.nets.values() for c, p in ports} == set(d.ports)
    assert set(d.labels) == set(spec.nets)
    obstacles = [("box", c, r) for c, r in d.boxes.items()] + [("name", c, r) for c, r in d.names.items()] + \
        [("label", n, r) for n, r in d.labels.items()]
    hits = [(net, kind, what) for net, segs in d.segments.items() for seg in segs
            for kind, what, rect in obstacles if through(seg, rect)]
    assert hits == []
    rects = list(d.labels.values()) + list(d.names.values()) + list(d.boxes.values())
    for i, a in enumerate(rects):               # labels, names and symbols apart from each other
        for b in rects[i + 1:]:
            assert not (a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]), (a, b)
    assert d.crossings <= 3 * len(spec.nets)


def arms(point, segs) -> int:
    """How many ways a net's lines leave a point (3 or more: a junction)."""
    px, py = point
    ways = set()
    for x0, y0, x1, y1 in segs:
        for (ax, ay), (bx, by) in (((x0, y0), (x1, y1)), ((x1, y1), (x0, y0))):
            on = min(ax, bx) - 1e-6 <= px <= max(ax, bx) + 1e-6 and min(ay, by) - 1e-6 <= py <= max(ay, by) + 1e-6
            if on and (abs(bx - px) > 1e-6 or abs(by - py) > 1e-6) and (abs(ax - bx) < 1e-6 or abs(ay - by) < 1e-6):
                ways.add((round(np.sign(bx - px)), round(np.sign(by - py))))
    return len(ways)


def test_the_junction_check_tells_a_tee_from_a_corner_and_a_crossing():
    assert arms((0, 0), [(-1, 0, 1, 0), (0, 0, 0, 1)]) == 3                    # a tee
    assert arms((0, 0), [(-1, 0, 0, 0), (0, 0, 0, 1)]) == 2                    # a corner
    assert arms((0, 0), [(-1, 0, 1, 0)]) == 2                                  # a line running through


def kinds(spec) -> dict:
    """What each part is, read here from its ports as an engineer would: what sets a pressure or a
    flow (the power unit), an actuator, a control valve (a signal moves it), or neither."""
    out = {}
    for name, comp in spec.components.items():
        hyd = [p for p in comp.ports if p.domain == "hydraulic"]
        moving = any(p.domain in ("mechanical", "rotary") for p in comp.ports)
        if hyd and (getattr(comp, "schematic_source", False) or all(p.role == "pressure" for p in hyd)):
            out[name] = "power"
        elif hyd and moving:
            out[name] = "actuator"
        elif hyd and any(p.domain == "signal" and p.role == "in" for p in comp.ports):
            out[name] = "valve"
        else:
            out[name] = "other"
    return out


def feeding_valves(spec, kind, actuator) -> set:
    """The control valves that feed an actuator: through its lines and what sits on them (CBVs,
    volumes), never through the power unit or another valve."""
    found, seen, todo = set(), {actuator}, [actuator]
    while todo:
        c = todo.pop()
        for ports in spec.nets.values():
            names = {n for n, _ in ports}
            if c not in names or any(kind[n] == "power" for n in names):
                continue
            if spec.components[c].port(next(p for n, p in ports if n == c)).domain != "hydraulic":
                continue
            for n in names - seen:
                seen.add(n)
                if kind[n] == "valve":
                    found.add(n)
                elif kind[n] == "other":
                    todo.append(n)
    return found



def violations(spec, d) -> list:
    """Where a drawing breaks ISO 1219-2 as a reviewer checks it on its geometry: energy upwards
    (every valve above the power unit, every actuator above the valves that feed it), a dot only
    where a net's own lines meet three ways, each cylinder's ports at their own chamber's end."""
    out = []
    y = {c: (r[1] + r[3]) / 2 for c, r in d.boxes.items()}
    for net, dots in d.junctions.items():
        out += [("dot", net, dot) for dot in dots if arms(dot, d.segments[net]) < 3]
    kind = kinds(spec)
    power = [c for c, k in kind.items() if k == "power"]
    for v in (c for c, k in kind.items() if k == "valve"):
        out += [("valve below the power unit", v, p) for p in power if y[v] <= y[p]]
    for a in (c for c, k in kind.items() if k == "actuator"):
        out += [("actuator below its valve", a, v) for v in feeding_valves(spec, kind, a) if y[a] <= y[v]]
    for c, comp in spec.components.items():
        if comp.type != "cylinder":
            continue
        x0, _, x1, _ = d.boxes[c]
        shapes = d.sketches[c].shapes                  # the rod: the line that leaves the barrel
        rod_end = max(max(px for px, _ in sh[1]) for sh in shapes if sh[0] == "path")
        barrel = next(sh for sh in shapes if sh[0] == "rect")
        if rod_end <= barrel[1][0] + barrel[2]:
            out.append(("rod not out at the right", c, rod_end))
        piston, rod = d.ports.get((c, "piston")), d.ports.get((c, "rod"))
        if piston and rod and not (piston[0] < (x0 + x1) / 2 and piston[0] < rod[0]):
            out.append(("ports at the wrong ends", c, (piston, rod)))
        if (c, "mech") in d.ports and d.ports[(c, "mech")][0] < x1 - 1e-9:
            out.append(("load not on the rod's end", c, d.ports[(c, "mech")]))
    return out


def test_the_convention_check_finds_a_drawing_upside_down_and_a_cylinder_reversed():
    spec = load_circuit(CIRCUITS / "crane.yaml")
    d = drawing(spec)
    assert violations(spec, d) == []
    flipped = {c: (x0, -y1, x1, -y0) for c, (x0, y0, x1, y1) in d.boxes.items()}
    d.boxes, boxes = flipped, d.boxes
    found = {v[0] for v in violations(spec, d)}
    assert {"valve below the power unit", "actuator below its valve"} <= found
    d.boxes = boxes
    d.ports[("cylinder", "piston")], d.ports[("cylinder", "rod")] = d.ports[("cylinder", "rod")], \
        d.ports[("cylinder", "piston")]
    assert [v[0] for v in violations(spec, d)] == ["ports at the wrong ends"]


@pytest.mark.parametrize("name", BUNDLED)
def test_drawn_by_the_conventions_an_engineer_reads(name):
    spec = load_circuit(CIRCUITS / f"{name}.yaml")
    d = drawing(spec)
    assert violations(spec, d) == []
    print(f"{name}: {d.crossings} line crossings")
    assert d.crossings <= {"crane": 0, "loader_crane": 10}.get(name, len(spec.nets))


@pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium package (.ci/run installs it)")
def test_every_schematic_opens_in_headless_chromium(tmp_path):
    imgs = []
    for name in BUNDLED:
        schematic_figure(load_circuit(CIRCUITS / f"{name}.yaml"), tmp_path / f"{name}.png")
        imgs.append(f'<h2>{name}</h2><img src="{name}.png" style="max-width:100%">'
                    f'<img src="{name}.svg" style="max-width:100%">')       # the vector drawing renders too
    (tmp_path / "all.html").write_text("<!DOCTYPE html><html><body>" + "".join(imgs) + "</body></html>")
    (tmp_path / "check.html").write_text(
        '<!DOCTYPE html><html><body><pre id="out">waiting</pre><iframe id="f" src="all.html"></iframe><script>'
        "document.getElementById('f').addEventListener('load', () => { const im = Array.from("
        "document.getElementById('f').contentDocument.images); document.getElementById('out').textContent = "
        "JSON.stringify({n: im.length, broken: im.filter(i => !(i.complete && i.naturalWidth > 200))"
        ".map(i => i.getAttribute('src'))}); });</script></body></html>")
    flags = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--allow-file-access-from-files",
             "--virtual-time-budget=15000"]
    dom = subprocess.run(flags + ["--dump-dom", (tmp_path / "check.html").as_uri()], capture_output=True,
                         text=True, timeout=120).stdout
    found = json.loads(re.search(r'<pre id="out">(.*?)</pre>', dom, re.S).group(1).replace("&quot;", '"'))
    assert found == {"n": 2 * len(BUNDLED), "broken": []}
    record = json.loads((tmp_path / "crane.json").read_text())   # the geometry record beside the drawing
    assert record["crossings"] == 0 and set(record["symbols"]) >= {"cbv", "dcv", "cylinder", "supply"}
    assert record["symbols"]["cylinder"]["box"][1] > record["symbols"]["dcv"]["box"][3]    # above its valve
    assert record["nets"]["rod_side"]["pilot"]                        # the CBV's pilot branch, dashed
    shot = tmp_path / "schematics.png"
    subprocess.run(flags + [f"--screenshot={shot}", "--window-size=1400,6000", (tmp_path / "all.html").as_uri()],
                   capture_output=True, timeout=120)
    assert shot.stat().st_size > 100_000
