"""The report of the crane, opened in headless Chromium: every image loads, the tables are there."""
import json
import re
import shutil
import subprocess
from html.parser import HTMLParser

import pytest
from typer.testing import CliRunner

from cli.main import app

from .conftest import CIRCUITS

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

CHECK = """<!DOCTYPE html><html><body><pre id="out">waiting</pre>
<iframe id="f" src="rep/index.html" style="width:1200px;height:800px"></iframe>
<script>
document.getElementById('f').addEventListener('load', () => {
  const d = document.getElementById('f').contentDocument;
  const imgs = Array.from(d.images);
  document.getElementById('out').textContent = JSON.stringify({
    images: imgs.length,
    broken: imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute('src')),
    sources: imgs.map(i => i.getAttribute('src')),
    sizing_rows: d.querySelectorAll('#sizing-table tbody tr').length,
    simulation_rows: d.querySelectorAll('#simulation-table tbody tr').length,
    energy_rows: d.querySelectorAll('#energy-table tbody tr').length,
    energy_figure: imgs.filter(i => i.getAttribute('src').endsWith('energy.png') && i.complete && i.naturalWidth > 0).length,
    parameter_rows: d.querySelectorAll('#parameters tbody tr').length,
    svg_nets: d.querySelectorAll('#schematic svg g.net').length,
    svg_titles: Array.from(d.querySelectorAll('#schematic svg g.net > title')).filter(t => t.textContent.includes(' bar over the run')).length,
    svg_text: Array.from(d.querySelectorAll('#schematic svg text')).map(t => t.textContent).join(' ').includes('piston_side'),
    title: d.title});
});
</script></body></html>"""

VOID = {"meta", "link", "img", "br", "hr", "input", "col", "source"}


class Balance(HTMLParser):
    """Every element closed in order (a cheap validity check beside the browser's)."""

    def __init__(self):
        super().__init__()
        self.stack, self.errors = [], []

    def handle_starttag(self, tag, attrs):
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if not self.stack or self.stack.pop() != tag:
            self.errors.append(f"unbalanced </{tag}> at {self.getpos()}")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("report")
    r = CliRunner().invoke(app, ["report", str(CIRCUITS / "crane.yaml"), "--out", str(tmp / "rep")])
    assert r.exit_code == 0, r.output
    return tmp


def test_report_is_balanced_html_with_a_print_stylesheet(report):
    html = (report / "rep" / "index.html").read_text()
    parser = Balance()
    parser.feed(html)
    assert not parser.errors and not parser.stack
    assert html.startswith("<!DOCTYPE html>") and 'lang="en"' in html
    assert "@media print" in (report / "rep" / "report.css").read_text()
    for needle in ("crane.yaml", "SHA-256", "Reading notes", "O (eq. 31)", "reference page", "paper"):
        assert needle in html, needle


@pytest.mark.skipif(CHROMIUM is None, reason="needs Debian's chromium package (.ci/run installs it)")
def test_report_in_headless_chromium_loads_every_image(report):
    (report / "check.html").write_text(CHECK)
    flags = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--allow-file-access-from-files",
             "--virtual-time-budget=15000"]
    dom = subprocess.run(flags + ["--dump-dom", (report / "check.html").as_uri()], capture_output=True,
                         text=True, timeout=120).stdout
    found = json.loads(re.search(r'<pre id="out">(.*?)</pre>', dom, re.S).group(1).replace("&quot;", '"'))
    assert found["images"] >= 5 and found["broken"] == [], found
    assert found["sizing_rows"] >= 10 and found["simulation_rows"] >= 4 and found["parameter_rows"] > 40
    assert found["energy_figure"] == 1 and found["energy_rows"] >= 3    # where the energy goes, drawn
    # the schematic inline as SVG: every net a group, the pressure nets titled with their range, the
    # net names real text (what the browser's find searches); the PNG beside it for print
    assert found["svg_nets"] >= 11 and found["svg_titles"] >= 3 and found["svg_text"], found
    assert any(i.endswith("schematic.png") for i in found["sources"]), found
    shot = report / "report_screenshot.png"
    subprocess.run(flags + [f"--screenshot={shot}", "--window-size=1200,2400", (report / "rep" / "index.html").as_uri()],
                   capture_output=True, timeout=120)
    assert shot.stat().st_size > 50_000


def test_report_lays_out_optimisation_and_calibration_results(tmp_path):
    from .synthetic import cbv_bench_data
    opt, cal = tmp_path / "opt", tmp_path / "cal"
    r = CliRunner().invoke(app, ["optimize", str(CIRCUITS / "crane.yaml"), "--concept", "classical", "--out", str(opt)])
    assert r.exit_code == 0, r.output
    data = cbv_bench_data(tmp_path / "bench.csv", {"spring_stiffness": 260e5, "cbv.flow_force.on": 1.0,
                                                   "cbv.flow_force.gain": 0.2})
    r = CliRunner().invoke(app, ["calibrate", str(CIRCUITS / "cbv_bench.yaml"), str(data), "--out", str(cal)])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(app, ["report", str(CIRCUITS / "crane.yaml"), "--with", str(opt), "--out", str(tmp_path / "r1")])
    html = (tmp_path / "r1" / "index.html").read_text()
    assert r.exit_code == 0 and 'class="table3"' in html and "classical" in html
    assert all((tmp_path / "r1" / src).exists() for src in re.findall(r'src="([^"]+\.png)"', html))
    r = CliRunner().invoke(app, ["report", str(CIRCUITS / "cbv_bench.yaml"), "--with", str(cal), "--out", str(tmp_path / "r2")])
    html = (tmp_path / "r2" / "index.html").read_text()
    assert r.exit_code == 0 and "cbv.flow_force" in html and "Selected effects" in html
    assert ">fitted<" in html                      # the fitted spring stiffness is marked as such
    r = CliRunner().invoke(app, ["report", str(CIRCUITS / "crane.yaml"), "--with", str(cal)])
    assert r.exit_code == 2 and "results of circuit 'cbv_bench', not 'crane'" in r.output


def test_parameter_sources_are_read_from_the_circuit_file(crane):
    from hydrolib.results.provenance import classify, parameter_rows
    rows = {(r["component"], r["parameter"]): r for r in parameter_rows(crane, fitted={"fluid.bulk_modulus": "1.2 GPa"})}
    assert rows[("dcv", "bandwidth")]["source"] == "paper"                 # "# Table 2"
    assert rows[("boom", "gyration_radius")]["source"] == "reference page"  # "# (ref) k_G"
    assert rows[("boom", "gravity")]["source"] == "library default"        # not in the file
    assert rows[("fluid", "bulk_modulus")]["source"] == "fitted"
    assert rows[("fluid", "bulk_modulus")]["value"] == "1.2 GPa"                  # the fitted value, not the start
    assert rows[("fluid", "bulk_modulus")]["note"].startswith("declared 1e+04 bar")
    assert rows[("cbv", "pilot_ratio")]["note"].startswith("$psi")
    assert rows[("dcv", "bandwidth")]["value"] == "30 rad/s"
    assert classify("(chosen) a choice") == "chosen" and classify("datasheet point") == "datasheet"
    assert ("cylinder", "viscous_friction.coefficient") not in rows      # an effect that is off


def test_a_datasheet_cv_is_labelled_datasheet(tmp_path):
    from hydrolib.api import load_model
    from hydrolib.results.provenance import parameter_rows
    bench = load_model(CIRCUITS / "cbv_bench.yaml")[0]
    rows = {(r["component"], r["parameter"]): r for r in parameter_rows(bench)}
    row = rows[("cbv", "flow_coefficient")]
    assert row["source"] == "datasheet" and "from nominal_flow at nominal_pressure_drop" in row["note"]


def test_schematic_draws_every_component(crane, tmp_path):
    from hydrolib.results.schematic import drawing, schematic_figure
    d = drawing(crane.spec)
    assert set(d.boxes) == set(crane.spec.components)
    assert len(set(d.boxes.values())) == len(d.boxes)                     # no two symbols on one spot
    assert schematic_figure(crane.spec, tmp_path / "s.png").stat().st_size > 20_000
    assert (tmp_path / "s.svg").stat().st_size > 20_000                   # and its vector drawing beside it


def test_a_linearisation_folder_puts_its_modes_and_bode_plot_in_the_report(tmp_path):
    from typer.testing import CliRunner

    from cli.main import app
    from .conftest import CIRCUITS
    lin = tmp_path / "lin"
    r = CliRunner().invoke(app, ["linearize", str(CIRCUITS / "meter_out.yaml"), "--at", "1", "--input", "cv",
                                 "--output", "v", "--out", str(lin)])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(app, ["report", str(CIRCUITS / "meter_out.yaml"), "--with", str(lin), "--out",
                                 str(tmp_path / "rep")])
    assert r.exit_code == 0, r.output
    html = (tmp_path / "rep" / "index.html").read_text()
    assert 'id="linearisation"' in html and "bode.png" in html and (tmp_path / "rep" / "with0" / "bode.png").exists()
    assert "60.8" in html        # the 61 rad/s hydraulic mode of the meter-out circuit, in the table


def test_a_set_value_is_shown_as_set_beside_what_the_file_declares(tmp_path):
    """The page says which values the command line replaced (the hash is the file's)."""
    out = tmp_path / "rep"
    r = CliRunner().invoke(app, ["report", str(CIRCUITS / "cylinder_lift.yaml"), "--set", "flow=10 l/min",
                                 "--out", str(out)])
    assert r.exit_code == 0, r.output
    html = (out / "index.html").read_text()
    row = next(m for m in re.findall(r"<tr class=\"src[^\"]*\">(.*?)</tr>", html, re.S) if ">flow<" in m)
    assert "<td>--set</td>" in row and "10 l/min" in row and "the file: 20 l/min" in row
    assert "<code>--set flow=10 l/min</code>" in html
