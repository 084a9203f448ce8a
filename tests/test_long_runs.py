"""Long duty cycles: a run too long to hold goes to disk a chunk at a time (solve/stored.py), a
figure keeps every peak however long the run, and a profile takes any number of points, written
out or read from a CSV file. Truth: the same run held in memory, np.interp on the points."""
import gc
import math

import numpy as np
import pytest

from hydrolib.analyses.metrics import evaluate, read_metrics
from hydrolib.api import load_model
from hydrolib.read.circuit import CircuitErrors
from hydrolib.results.files import write_results
from hydrolib.results.plots import _Envelope
from hydrolib.solve import simulate as simulate_module
from hydrolib.solve import stored
from hydrolib.solve.simulate import simulate

from .conftest import CIRCUITS


def test_a_stored_run_gives_the_metrics_and_the_file_of_one_held_in_memory(tmp_path, monkeypatch):
    """The crane's cycle forced to disk in chunks of 2000 rows: every metric within 1e-5 of the
    held run (a chunk starts with a fresh Jacobian, so the steps differ by rounding), the results
    file the same columns and rows, and the run's folder gone with its solution."""
    model, values = load_model(CIRCUITS / "crane.yaml", {})
    metrics = read_metrics(model)
    held = simulate(model, None, values)
    monkeypatch.setattr(simulate_module, "STREAM_VALUES", 0)
    monkeypatch.setattr(stored, "CHUNK_ROWS", 2000)
    disk = simulate(model, None, values)
    assert isinstance(disk.y, stored.DiskColumns) and disk.stats["stored"]
    a, b = evaluate(held, metrics), evaluate(disk, metrics)
    for name in a:
        assert b[name] == pytest.approx(a[name], rel=1e-5, abs=1e-9), name   # rtol is 5e-6
    assert np.array_equal(disk.y[-1], disk.y[:, list(range(model.n_states))][-1])
    write_results(held, tmp_path / "held.csv")
    write_results(disk, tmp_path / "disk.csv")
    lines_h, lines_d = (tmp_path / "held.csv").read_text().splitlines(), (tmp_path / "disk.csv").read_text().splitlines()
    assert lines_h[0] == lines_d[0] and len(lines_h) == len(lines_d) == held.t.size + 1
    folder = disk.y.folder.parent
    assert folder.exists()
    del disk, b
    gc.collect()
    assert not folder.exists()


def test_a_long_run_writes_the_same_file_by_blocks(tmp_path, monkeypatch):
    """The CSV is written by blocks of rows: text identical to one written at once."""
    model, values = load_model(CIRCUITS / "meter_out.yaml", {})
    sol = simulate(model, None, values)
    write_results(sol, tmp_path / "one.csv")
    from hydrolib.results import files
    monkeypatch.setattr(files, "CSV_BLOCK", 7)
    write_results(sol, tmp_path / "blocks.csv")
    assert (tmp_path / "one.csv").read_bytes() == (tmp_path / "blocks.csv").read_bytes()


def test_a_figure_keeps_every_peak_of_a_long_oscillation():
    class Run:   # a million samples of a 37 Hz oscillation with one spike: what a figure must show
        t = np.linspace(0.0, 1000.0, 1_000_001)
        x = np.sin(2 * math.pi * 37 * t) * (1 + 0.001 * t)

        def __getitem__(self, name):
            return self.x
    run = Run()
    run.x[654_321] = 5.0
    t, x = _Envelope(run).series("x", 1.0)
    assert x.size <= 4 * 2000 and x.max() == 5.0 and x.min() == pytest.approx(run.x.min())
    assert np.all(np.diff(t) >= 0)                      # drawn in time order


def test_the_optimum_figure_keeps_the_pressure_peak_it_is_judged_by(tmp_path, monkeypatch):
    """The optimum's pressures over 25 001 samples with one 1 ms spike of 40 bar: the drawn line
    holds it (one sample in five, as drawn before, missed it four times in five)."""
    from hydrolib.analyses.optimize import figures
    model = load_model(CIRCUITS / "volume_charge.yaml")
    model = model[0] if isinstance(model, tuple) else model

    class Run:
        t = np.linspace(0.0, 25.0, 25_001)
        p = 100e5 + 1e5 * np.sin(2 * math.pi * 0.5 * t)
        p[12_346] = 140e5

        def __init__(self):
            self.model = model

        def __getitem__(self, name):
            return self.p
    drawn = {}
    monkeypatch.setattr(figures, "_save", lambda fig, path, margins=None: drawn.setdefault("fig", fig) and path)
    figures.optimum_figure([Run()], ["lowering"], "optimum", tmp_path / "o.png")
    line = drawn["fig"].axes[0].lines[0]
    assert np.max(line.get_ydata()) == 140.0 and line.get_xdata().size <= 4 * 2000


PROFILE = """name: long_profile
fluid: {{bulk_modulus: 1.0e9 Pa}}
components:
  src: {{type: pressure_source}}
  orifice: {{type: orifice, flow_coefficient: 1e-7 m^3/s/Pa^0.5}}
  vol: {{type: volume, volume: 1 l}}
  prof: {{type: profile, points: {points}}}
connections:
  s: [src.out, orifice.a]
  v: [orifice.b, vol.a]
  c: [prof.out, src.value]
outputs:
  p_src: {{signal: s.p, unit: bar}}
metrics: {{t_end: 30 s}}
"""
T = np.arange(300) * 0.1
P = 200 * np.sin(T * 2)        # bar: 300 points, a duty cycle no 16-point profile can hold


def _write(tmp_path, points, csv=None):
    if csv is not None:
        (tmp_path / "duty.csv").write_text(csv)
    path = tmp_path / "c.yaml"
    path.write_text(PROFILE.format(points=points))
    return path


def test_a_profile_of_300_points_is_linear_between_them(tmp_path):
    inline = "[" + ", ".join(f"[{t:.1f} s, {p:.6f} bar]" for t, p in zip(T, P)) + "]"
    model, values = load_model(_write(tmp_path, inline), {})
    sol = simulate(model, None, values)
    assert np.allclose(sol["s.p"], np.interp(sol.t, T, P * 1e5), rtol=0, atol=1.0)   # points written to 1e-6 bar


def test_a_profile_read_from_a_csv_file_is_the_one_written_out(tmp_path):
    rows = "".join(f"{t:.1f},{p:.6f}\n" for t, p in zip(T, P))
    model, values = load_model(_write(tmp_path, "{file: duty.csv}", "time [s],p_set [bar]\n" + rows), {})
    sol = simulate(model, None, values)
    assert np.allclose(sol["s.p"], np.interp(sol.t, T, P * 1e5), rtol=0, atol=1.0)   # points written to 1e-6 bar
    assert model.spec.components["prof"].signal_quantity("out") == "pressure"


@pytest.mark.parametrize("points, csv, words", [
    ("{file: duty.csv}", "time [s],a [bar],b [bar]\n0,1,2\n1,2,3\n2,3,4\n", "name one as column"),
    ("{file: duty.csv, column: c}", "time [s],a [bar]\n0,1\n1,2\n2,3\n", "has columns a"),
    ("{file: missing.csv}", None, "missing.csv"),
    ("{file: duty.csv, colum: a}", "time [s],a [bar]\n0,1\n1,2\n2,3\n", "expected {file: CSV, column: NAME}"),
    ("{file: duty.csv}", "time [s],a [bar]\n0,1\n0,2\n2,3\n", "duty.csv:3"),
])
def test_a_wrong_profile_file_is_refused_at_its_key(tmp_path, points, csv, words):
    with pytest.raises(CircuitErrors, match=words) as exc:
        load_model(_write(tmp_path, points, csv), {})
    assert "c.yaml:7:" in str(exc.value)          # the profile's line


def test_compare_draws_the_model_at_its_output_rate_and_reads_the_errors_at_the_samples(tmp_path):
    from hydrolib.analyses.calibrate.run import run_compare
    from hydrolib.errors import HydroError
    data = [CIRCUITS.parent / "tests" / "data" / "seal_friction" / "oring_1bar.csv"]
    plain = run_compare(CIRCUITS / "seal_friction.yaml", data, {}, lambda name: tmp_path / "a")
    fine = run_compare(CIRCUITS / "seal_friction.yaml", data, {}, lambda name: tmp_path / "b", output_rate=200.0)
    assert fine["total_nrmse"] == plain["total_nrmse"]
    assert (tmp_path / "b" / "compare_oring_1bar.png").stat().st_size > 10_000
    with pytest.raises(HydroError, match="--output-rate"):
        run_compare(CIRCUITS / "seal_friction.yaml", data, {}, lambda name: tmp_path / "c", output_rate=0.0)
