"""The real commands: files written, JSON keys, exit codes."""
import json

import pytest

from typer.testing import CliRunner

from cli.main import app

from .conftest import CIRCUITS


def test_simulate_crane_writes_results_figures_and_summary(tmp_path):
    js = tmp_path / "s.json"
    r = CliRunner().invoke(app, ["simulate", str(CIRCUITS / "crane.yaml"), "--set", "psi=1",
                                 "--out", str(tmp_path), "--json", str(js)])
    assert r.exit_code == 0, r.output
    summary = json.loads(js.read_text())
    for key in ("oscillation", "p2_ss_max", "p3_ss_max", "xi_cbv_mean"):
        assert isinstance(summary[key], float)
    assert summary["parameters"]["psi"] == 1.0
    assert {"method", "rhs_evals", "wall_s", "success"} <= set(summary["solver"])
    header = (tmp_path / "results.csv").read_text().splitlines()[0]
    assert header.startswith("time [s],u_ref [-],p1 [bar],p2 [bar],p3 [bar],s [m],line.p [bar]")
    for png in ("position.png", "pressures.png", "openings.png"):
        assert (tmp_path / png).stat().st_size > 10_000


def test_the_crane_figures_show_the_peaks_of_its_results(tmp_path, monkeypatch):
    """The pressures figure of a default `hydro simulate` on the crane (25 001 samples) holds
    max |p2| and max |p3| of results.csv to 0.1 bar, from a few thousand of its points."""
    import numpy as np
    from hydrolib.figure_canvas import ENVELOPE_BINS
    from hydrolib.results import plots
    drawn, real = {}, plots._save

    def keep(fig, path, margins=None):   # the sheet is drawn again for each figure: read it now
        drawn[path.name] = {ln.get_label(): np.asarray(ln.get_ydata(), float) for ln in fig.axes[0].lines}
        return real(fig, path, margins)
    monkeypatch.setattr(plots, "_save", keep)
    r = CliRunner().invoke(app, ["simulate", str(CIRCUITS / "crane.yaml"), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    rows = np.loadtxt(tmp_path / "results.csv", delimiter=",", skiprows=1)
    header = (tmp_path / "results.csv").read_text().splitlines()[0].split(",")
    lines = drawn["pressures.png"]
    for name in ("p2", "p3"):
        col = rows[:, header.index(f"{name} [bar]")]
        line = next(y for label, y in lines.items() if label.split()[0] == name)
        assert np.max(np.abs(line)) == pytest.approx(np.max(np.abs(col)), abs=0.1)
        assert line.size <= 4 * ENVELOPE_BINS + 2 < col.size      # a few thousand of 25 001


def test_results_read_back_like_measured_data(tmp_path):
    from hydrolib.read.data import read_data
    r = CliRunner().invoke(app, ["simulate", str(CIRCUITS / "cbv_bench.yaml"), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    data = read_data(tmp_path / "results.csv")
    assert data["Q"][0] == "l/min"
    assert abs(data["Q"][1][-1] - 100 / 60000) < 1e-12  # back in SI
    assert data["p2"][1].max() > 100e5


def test_components_lists_library_and_one_type():
    r = CliRunner().invoke(app, ["components"])
    assert r.exit_code == 0 and "counterbalance_valve" in r.output
    r = CliRunner().invoke(app, ["components", "counterbalance_valve"])
    assert r.exit_code == 0
    for word in ("pilot_ratio", "flow_force", "hysteresis", "bar"):
        assert word in r.output
    r = CliRunner().invoke(app, ["components", "cylindr"])
    assert r.exit_code == 2 and "did you mean 'cylinder'" in r.output


def test_every_bracket_in_an_option_help_is_printed():
    """Rich reads [..] as markup: "simulated time [s]" printed as "simulated time " and
    "needs hydro[dask]" as "needs hydro". Every bracketed unit or extra a help text names shows."""
    import re

    import typer
    group = typer.main.get_command(app)
    for name, cmd in group.commands.items():
        shown = CliRunner().invoke(app, [name, "--help"], terminal_width=200).output
        shown = " ".join(shown.replace("│", " ").split())
        for p in cmd.params:
            for group_text in re.findall(r"\[[^\]]*\]", (p.help or "").replace("\\[", "[")):
                assert group_text in shown, (name, p.name, group_text)


def test_simulate_without_figures_writes_the_same_numbers_and_no_png(tmp_path):
    """--no-figures, for scripted runs: results.csv, summary.json and energy.csv, byte for byte the
    numbers of a run with its figures, and no PNG."""
    runs = {}
    for tag, extra in (("with", []), ("without", ["--no-figures"])):
        out = tmp_path / tag
        r = CliRunner().invoke(app, ["simulate", str(CIRCUITS / "meter_out.yaml"), "--out", str(out), *extra])
        assert r.exit_code == 0, r.output
        runs[tag] = out
    assert not list(runs["without"].glob("*.png")) and list(runs["with"].glob("*.png"))
    assert (runs["with"] / "results.csv").read_bytes() == (runs["without"] / "results.csv").read_bytes()
    assert (runs["with"] / "energy.csv").read_bytes() == (runs["without"] / "energy.csv").read_bytes()
    a, b = (json.loads((runs[t] / "summary.json").read_text())["metrics"] for t in ("with", "without"))
    assert a == b


def test_simulate_without_figures_does_not_load_matplotlib(tmp_path):
    """A scripted run pays for no figure: matplotlib (0.45 s of CPU to import, half a warm crane
    simulate) is not loaded at all under --no-figures, and is where figures are drawn."""
    import subprocess
    import sys
    code = ("import sys; from cli.main import main; sys.argv = ['hydro', *sys.argv[1:]]\n"
            "try:\n    main()\nexcept SystemExit:\n    pass\n"
            "print('matplotlib' in sys.modules)")
    for extra, loaded in (([], "True"), (["--no-figures"], "False")):
        r = subprocess.run([sys.executable, "-c", code, "simulate", str(CIRCUITS / "meter_out.yaml"),
                            "--out", str(tmp_path / loaded), *extra], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        assert r.stdout.strip().splitlines()[-1] == loaded, r.stdout
