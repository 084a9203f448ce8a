"""The schematic of every bundled circuit, measured on its geometry (issue 25): each component its
own symbol in its own box, every port where a line meets the box and named, every net routed and
labelled, and no line through a symbol, a component's name or a label. Then the drawings in
headless Chromium."""
import json
import re
import shutil
import subprocess

import pytest

from hydrolib.read.circuit import load_circuit
from hydrolib.component import SIGNAL, Component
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
        own = type(comp).symbol is not Component.symbol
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


@pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium package (.ci/run installs it)")
def test_every_schematic_opens_in_headless_chromium(tmp_path):
    imgs = []
    for name in BUNDLED:
        schematic_figure(load_circuit(CIRCUITS / f"{name}.yaml"), tmp_path / f"{name}.png")
        imgs.append(f'<h2>{name}</h2><img src="{name}.png" style="max-width:100%">')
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
    assert found == {"n": len(BUNDLED), "broken": []}
    shot = tmp_path / "schematics.png"
    subprocess.run(flags + [f"--screenshot={shot}", "--window-size=1400,6000", (tmp_path / "all.html").as_uri()],
                   capture_output=True, timeout=120)
    assert shot.stat().st_size > 100_000
