"""Calibration: data with an undeclared effect in it gets that effect back, data without gets none."""
import json

import numpy as np
import pytest
from typer.testing import CliRunner

from cli.main import app
from hydrolib.api import load_model
from hydrolib.analyses.calibrate.run import run_calibration
from hydrolib.errors import HydroError
from hydrolib.solve.simulate import simulate

from .conftest import CIRCUITS, ROOT
from .synthetic import STABLE, cbv_bench_data, crane_data, seal_data

SEAL = ROOT / "tests" / "data" / "seal_friction"   # a copy of ../shared/data/seal_friction (CC0)
NOISE = {"p1": 0.5, "p2": 0.5, "p3": 0.5, "s": 0.5, "F": 0.2}   # bar, mm, N: what the generators add

# The crane's entrained air, deadband and hose resistance are traced on independent data in
# test_calibrate_independent.py (the crane written again from the reference page, each at its true
# value); the same cases on hydro's own data, a consistency check only, are not repeated here (75 s
# of CI); bench/bench_calibrate.py times the crane with air on hydro's data.
CASES = [  # (circuit, component, effect, {parameter: true value}) ; None = no effect in the data
    ("crane", "cylinder", "leakage", {"cylinder.leakage.coefficient": 5e-12}),
    ("crane", None, None, {}),
    ("cbv_bench", "cbv", "flow_force", {"cbv.flow_force.gain": 0.2}),
    ("cbv_bench", "cbv", "hysteresis", {"cbv.hysteresis.band": 10e5}),
    ("cbv_bench", None, None, {}),
    ("seal_friction", "cylinder", "pressure_friction", {"cylinder.pressure_friction.coefficient": 0.015}),
    ("seal_friction", "cylinder", "viscous_friction", {"cylinder.viscous_friction.coefficient": 300.0}),
    ("seal_friction", None, None, {}),
]


def _data(circuit, tmp_path, values):
    if circuit == "crane":
        return [crane_data(tmp_path / "crane.csv", values)], STABLE
    if circuit == "cbv_bench":
        return [cbv_bench_data(tmp_path / "bench.csv", {"spring_stiffness": 260e5, **values})], {}
    return seal_data(tmp_path, values), {}


@pytest.mark.parametrize("circuit, component, effect, truth", CASES,
                         ids=[f"{c[0]}-{c[2] or 'no_effect'}" for c in CASES])
def test_the_missing_effect_is_found_and_the_error_falls_to_the_noise(tmp_path, circuit, component, effect, truth):
    values = {**truth, **({f"{component}.{effect}.on": 1.0} if effect else {})}
    files, sets = _data(circuit, tmp_path, values)
    r = run_calibration(CIRCUITS / f"{circuit}.yaml", files, sets, lambda name: tmp_path / "out")
    got = [(s["component"], s["effect"]) for s in r["selected"]]
    assert got == ([(component, effect)] if effect else []), r["verdict"]
    for name, value in truth.items():
        p = r["fit"][name]
        unit_value = p["value"] / value
        assert unit_value == pytest.approx(_in(p["unit"], 1.0), rel=0.1), (name, p)
    for name, e in r["error_after"]["signals"].items():
        assert e["rms"] < 1.1 * NOISE[name], (name, e)      # at the noise floor
    if effect:
        assert r["error_before"]["total_nrmse"] > 1.2 * r["error_after"]["total_nrmse"]
        assert not r["residual_before"][next(iter(r["residual_before"]))]["white"]
    else:
        assert r["error_after"] == r["error_before"]
        assert "the declared model explains the data" in r["verdict"].lower()


def _in(unit, si):
    """Display units used in the JSON (for the ratio value/truth)."""
    from hydrolib.units import registry
    return si / float(registry().Quantity(1.0, unit).to_base_units().magnitude) if unit not in ("-", "") else si


def test_cbv_bench_recovers_the_spring_stiffness_and_eq_14_16_agrees(tmp_path):
    path = cbv_bench_data(tmp_path / "bench.csv", {"spring_stiffness": 260e5}, noise=False)
    r = run_calibration(CIRCUITS / "cbv_bench.yaml", [path], {}, lambda name: tmp_path, effects="none")
    assert r["fit"]["spring_stiffness"]["value"] == pytest.approx(260.0, rel=0.02)
    assert r["paper_estimate"]["spring_stiffness_eq14_16"]["value"] == pytest.approx(260.0, rel=0.02)


@pytest.fixture(scope="module")
def seal_calibration(tmp_path_factory):
    if not SEAL.exists():
        pytest.skip(f"the measured data are not at {SEAL}")
    out = tmp_path_factory.mktemp("seal")
    files = [SEAL / "oring_1bar.csv", SEAL / "oring_5bar.csv"]
    return run_calibration(CIRCUITS / "seal_friction.yaml", files, {}, lambda name: out), files, out


def test_real_seal_data_trace_the_residual_to_pressure_friction(seal_calibration):
    r, _, _ = seal_calibration
    before = r["residual_before"]["F"]
    top = next(iter(before["correlations"]))
    assert top == "sign(v)·piston_side.p" and before["correlations"][top] > 0.5   # grows with pressure
    first = [c for c in r["candidates"] if c["round"] == 1 and c["accepted"]]
    assert [(c["component"], c["effect"]) for c in first] == [("cylinder", "pressure_friction")]
    assert 0.005 < r["fit"]["cylinder.pressure_friction.coefficient"]["value"] < 0.05
    assert r["error_after"]["signals"]["F"]["rms"] < 0.5 * r["error_before"]["signals"]["F"]["rms"]


def _compare_rms(circuit, data, tmp_path) -> float:
    """RMS of the rod force by `hydro compare`, as a user would measure it."""
    js = tmp_path / "e.json"
    res = CliRunner().invoke(app, ["compare", str(circuit), str(data), "--out", str(tmp_path), "--json", str(js)])
    assert res.exit_code == 0, res.output
    return json.loads(js.read_text())["signals"]["F"]["rms"]


def test_calibrated_seal_circuit_matches_each_file_better_with_hydro_compare(seal_calibration, tmp_path):
    r, files, _ = seal_calibration
    for f in files:
        declared, calibrated = (_compare_rms(c, f, tmp_path) for c in (CIRCUITS / "seal_friction.yaml",
                                                                        r["calibrated_circuit"]))
        assert calibrated < 0.6 * declared, (f.name, declared, calibrated)


def test_calibrated_seal_circuit_predicts_a_pressure_it_never_saw(seal_calibration, tmp_path):
    """Held out: one stroke of the same test at 3 bar (tests/data, CC0)."""
    r, _, _ = seal_calibration
    held_out = ROOT / "tests" / "data" / "oring_3bar_part.csv"
    declared, calibrated = (_compare_rms(c, held_out, tmp_path) for c in (CIRCUITS / "seal_friction.yaml",
                                                                           r["calibrated_circuit"]))
    assert calibrated < 0.6 * declared, (declared, calibrated)


def test_calibrated_circuit_runs_as_is(seal_calibration):
    r, _, _ = seal_calibration
    model, _ = load_model(r["calibrated_circuit"])
    th = model.theta()
    assert th[model.layout.param_index["cylinder.pressure_friction.on"]] == 1.0
    assert simulate(model, 1.0).stats["success"]


def test_bad_data_names_file_column_and_row(tmp_path):
    good = "time [s],s [mm],p [bar],F [N]\n0,0,1,50\n0.01,0.1,1,50.2\n0.02,0.2,1,50.1\n"
    cases = {
        "no_output.csv": (good.replace("F [N]", "G [N]"), r"no_output.csv:1: .*no column matches the circuit's outputs"),
        "no_input.csv": (good.replace("p [bar]", "q [bar]"), r"no_input.csv:1: .*missing column 'p'"),
        "time.csv": (good.replace("0.02,", "0.01,"), r"time.csv:4: .*time does not increase"),
        "unit.csv": (good.replace("[bar]", "[blorp]"), r"unit.csv:1: .*column 'p': cannot read the unit"),
        "quantity.csv": (good.replace("F [N]", "F [bar]"), r"quantity.csv:1: .*column 'F': unit 'bar' is not a force"),
        "input_unit.csv": (good.replace("p [bar]", "p [mm]"), r"input_unit.csv:1: .*column 'p': unit 'mm' is not a quantity in bar"),
        "number.csv": (good.replace("50.2", "5O.2"), r"number.csv:3: .*column 'F': '5O.2' is not a number"),
    }
    for name, (text, pattern) in cases.items():
        (tmp_path / name).write_text(text)
        res = CliRunner().invoke(app, ["compare", str(CIRCUITS / "seal_friction.yaml"), str(tmp_path / name)])
        assert res.exit_code == 2, (name, res.output)
        assert len(res.output.strip().splitlines()) == 1, res.output
        import re
        assert re.search(pattern, res.output), (name, res.output)


def test_fit_bounds_outside_the_parameter_range_are_refused(tmp_path):
    text = (CIRCUITS / "seal_friction.yaml").read_text().replace(
        "cylinder.piston_diameter: {min: 24 mm, max: 26 mm}", "cylinder.piston_diameter: {min: 0.1 mm, max: 26 mm}")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    data = tmp_path / "d.csv"
    data.write_text("time [s],s [mm],p [bar],F [N]\n0,0,1,50\n0.01,0.1,1,50.2\n")
    res = CliRunner().invoke(app, ["calibrate", str(bad), str(data)])
    line = next(i for i, s in enumerate(text.splitlines(), 1) if "cylinder.piston_diameter: {min" in s)
    assert res.exit_code == 2 and f"bad.yaml:{line}:" in res.output and "must lie inside its range" in res.output
    res = CliRunner().invoke(app, ["calibrate", str(CIRCUITS / "seal_friction.yaml"), str(data),
                                   "--fit", "cylinder.static_friction=-5:10"])
    assert res.exit_code == 2 and "--fit cylinder.static_friction=-5:10" in res.output


def test_noise_level_estimate_on_a_smooth_signal():
    from hydrolib.analyses.calibrate.fit import noise_level
    t = np.linspace(0, 10, 5001)
    x = 100 * np.sin(t) + np.random.default_rng(0).normal(0, 0.5, t.size)
    assert noise_level(x) == pytest.approx(0.5, rel=0.05)


def test_selection_raises_no_error_on_unknown_effect_list(tmp_path):
    # spool friction in the data, so that the declared fit leaves a structured residual and the
    # rounds run: only the effect asked for is tried
    path = cbv_bench_data(tmp_path / "b.csv", {"spring_stiffness": 260e5, "cbv.hysteresis.on": 1.0,
                                               "cbv.hysteresis.band": 10e5})
    r = run_calibration(CIRCUITS / "cbv_bench.yaml", [path], {}, lambda n: tmp_path, effects=["cbv.flow_force"])
    assert {c["effect"] for c in r["candidates"]} == {"flow_force"}
    with pytest.raises(HydroError):
        run_calibration(CIRCUITS / "cbv_bench.yaml", [], {}, lambda n: tmp_path)


def test_the_error_summary_sets_a_constant_offset_apart():
    """model − measured = 0.8 N everywhere plus ±0.3 N alternating: bias 0.8 N, RMS about it 0.3 N,
    RMS sqrt(0.8² + 0.3²) (a sensor's zero is not a dynamic effect: hydro compare shows it apart)."""
    from hydrolib.analyses.calibrate.compare import error_summary
    from hydrolib.analyses.calibrate.data import Experiment
    model, _ = load_model(CIRCUITS / "seal_friction.yaml")
    meas = np.linspace(50.0, 150.0, 1000)
    pred = meas + 0.8 + 0.3 * np.where(np.arange(1000) % 2, 1.0, -1.0)
    exp = Experiment("x", "x.csv", np.arange(1000) * 0.01, {}, {"F": meas})
    e = error_summary(model, [exp], [{"F": pred}])["signals"]["F"]
    assert e["unit"] == "N" and e["bias"] == pytest.approx(0.8) and e["rms_about_bias"] == pytest.approx(0.3)
    assert e["rms"] == pytest.approx(np.hypot(0.8, 0.3))


def test_every_candidates_small_start_is_a_point_of_its_scan():
    """A candidate's local fit runs from its scans' best point only: the small start (a tenth of
    the typical value) must be on the first scan's grid, so that it is weighed there."""
    from hydrolib.analyses.calibrate.candidates import SCAN_POINTS, SCAN_POINTS_ALONE, candidates, scan_grid
    for name in ("crane.yaml", "cbv_bench.yaml", "seal_friction.yaml"):
        model, _ = load_model(CIRCUITS / name)
        for c in candidates(model, model.theta()):
            for p in c.params:
                grid = scan_grid(p, SCAN_POINTS_ALONE if len(c.params) == 1 else SCAN_POINTS)
                assert np.min(np.abs(grid - p.start)) <= 1e-12 * max(abs(p.start), 1e-300), (c.effect, p.name)


def test_the_rounds_stop_only_on_a_residual_that_is_white_at_the_noise():
    """White unit-variance noise: nothing to explain. A faint AR(1) (lag-1 0.08-0.09 over 2 000
    samples, what 2 % air absorbed by the declared fit left on the loaded cylinder) or noise 1.2 σ
    wide is not."""
    from hydrolib.analyses.calibrate.residual import lag1
    from hydrolib.analyses.calibrate.residual_tests import white_at_noise
    rng = np.random.default_rng(4)
    white = rng.normal(size=2000)
    faint = np.zeros(2000)
    for i in range(1, 2000):
        faint[i] = 0.11 * faint[i - 1] + white[i]
    assert 0.08 < lag1(faint) < 0.09
    assert white_at_noise([(0, "p", white), (0, "s", rng.normal(size=5000))])
    assert not white_at_noise([(0, "p", faint / faint.std()), (0, "s", rng.normal(size=5000))])
    assert not white_at_noise([(0, "p", 1.2 * white)])


def test_candidate_fits_on_a_dask_cluster_give_the_same_calibration(tmp_path, monkeypatch):
    distributed = pytest.importorskip("distributed", reason="Dask is the optional extra hydro[dask]")
    from hydrolib.analyses.calibrate import remote
    path = cbv_bench_data(tmp_path / "b.csv", {"spring_stiffness": 260e5, "cbv.flow_force.on": 1.0,
                                               "cbv.flow_force.gain": 0.2})
    here = run_calibration(CIRCUITS / "cbv_bench.yaml", [path], {}, lambda n: tmp_path / "here", workers=1)
    ran = []   # the worker's lookup of run_job (threads of this process: the test sees its calls)
    real = remote.run_job
    monkeypatch.setattr(remote, "run_job", lambda model, exps, job: ran.append(job.round) or real(model, exps, job))
    # worker threads in this process (they see the patched lookup), reached by tcp as a user's would be
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp://",
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        r = CliRunner().invoke(app, ["calibrate", str(CIRCUITS / "cbv_bench.yaml"), str(path), "--scheduler",
                                     cluster.scheduler_address, "--out", str(tmp_path / "there"),
                                     "--json", str(tmp_path / "there.json")])
    assert r.exit_code == 0, r.output
    there = json.loads((tmp_path / "there.json").read_text())
    assert [s["effect"] for s in here["selected"]] == ["flow_force"]
    here = json.loads(json.dumps(here))       # as written: tuples are lists there
    assert there["selected"] == here["selected"] and there["fit"] == here["fit"]
    assert [(c["effect"], c["delta_bic"]) for c in there["candidates"]] == \
        [(c["effect"], c["delta_bic"]) for c in here["candidates"]]
    assert len(ran) == len(here["candidates"])     # every candidate's refit was a task on the cluster


def test_calibrate_workers_and_scheduler_errors_are_one_line(tmp_path, monkeypatch):
    pytest.importorskip("distributed", reason="Dask is the optional extra hydro[dask]")
    from hydrolib.analyses import cluster
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT", "1s")
    path = cbv_bench_data(tmp_path / "b.csv", {"spring_stiffness": 260e5})
    base = ["calibrate", str(CIRCUITS / "cbv_bench.yaml"), str(path), "--out", str(tmp_path)]
    r = CliRunner().invoke(app, base + ["--workers", "0"])
    assert r.exit_code == 2 and "--workers must be at least 1" in r.output
    r = CliRunner().invoke(app, base + ["--scheduler", "tcp://127.0.0.1:1"])
    assert r.exit_code == 2 and "cannot reach a Dask scheduler at 'tcp://127.0.0.1:1'" in r.output, r.output
    assert r.output.count("error:") == 1


def test_overlay_lines_break_where_the_record_has_a_gap():
    """A 2.7 s pause in a 100 Hz record (as the 3 bar seal file has) is not drawn as a straight line."""
    from hydrolib.analyses.calibrate.figures import broken_at_gaps
    t = np.concatenate([np.arange(0, 0.12, 0.01), 2.77 + np.arange(0, 0.5, 0.01)])
    y = np.sin(t)
    tb, yb = broken_at_gaps(t, y)
    assert np.isnan(tb).sum() == 1 and np.isnan(yb[12]) and tb[11] == pytest.approx(0.11) and tb[13] == 2.77
    assert np.array_equal(tb[~np.isnan(tb)], t) and np.array_equal(yb[~np.isnan(yb)], y)
    assert not np.isnan(broken_at_gaps(np.arange(0, 1, 0.01))[0]).any()     # a record without gaps is drawn whole


def test_overlay_figure_keeps_every_spike_of_a_long_record(tmp_path, monkeypatch):
    """A 40 000-sample record with one outlier of 9 bar and a gap: the overlay's measured points and
    its residual line hold the outlier (a stride of 10 drew it only if it fell on a kept sample),
    each line stays broken at the gap, and no more points are drawn than a screen shows."""
    from types import SimpleNamespace
    from hydrolib.analyses.calibrate import figures
    t = np.concatenate([np.arange(0, 20, 1e-3), 25 + np.arange(0, 20, 1e-3)])   # 5 s pause
    meas = 50e5 + 1e5 * np.sin(2 * np.pi * 3 * t)
    meas[12_347] += 9e5                                                          # the outlier
    pred = 50e5 + 1e5 * np.sin(2 * np.pi * 3 * t)
    exp = SimpleNamespace(t=t, outputs={"p": meas})
    monkeypatch.setattr(figures, "signal_unit", lambda model, name: ("bar", 1e-5))
    drawn = {}
    monkeypatch.setattr(figures, "_save", lambda fig, path, margins=None: drawn.setdefault("fig", fig) and path)
    figures.overlay_figure(None, exp, {"after": {"p": pred}}, tmp_path / "o.png", "spike")
    top, residual = drawn["fig"].axes[:2]
    points, model_line = top.lines[0], top.lines[1]
    r_line = residual.lines[0]
    assert np.nanmax(points.get_ydata()) == pytest.approx(59.0 + np.sin(2 * np.pi * 3 * t[12_347]))
    assert np.nanmin(r_line.get_ydata()) == pytest.approx(-9.0)                  # model − measured
    for line in (points, model_line, r_line):
        x = np.asarray(line.get_xdata(), float)
        assert x.size <= 2 * figures.ENVELOPE_BINS + 4                           # a screen's worth
        assert np.isnan(x).sum() == 1 and x[np.argmax(np.isnan(x)) + 1] == 25.0     # the line resumes after the pause
        assert np.all(np.diff(x[~np.isnan(x)]) >= 0)                             # in time order


def test_a_dictionary_shape_the_refit_shrank_to_nothing_is_dropped():
    """A sum of shapes is refitted without any coefficient below 1 % of its largest (all are sizes
    at one common scale): on the clean independent CBV bench with only ψ free, the sum had kept a
    0.0003 l/min seat leak beside a 40 l/min gain, and the verdict named it."""
    from hydrolib.analyses.calibrate.fit import FitParam
    from hydrolib.analyses.calibrate.sparse_terms import _weighty
    shapes = [FitParam(f"cbv.flow_terms.{n}", "flow", -1.0, 1.0, 0.0) for n in ("seat_leak", "gain", "bypass")]
    kept = _weighty(shapes, [5.7e-9, 6.7e-4, -2e-5])
    assert [p.name.rsplit(".", 1)[1] for p in kept] == ["gain", "bypass"]
    assert [p.start for p in kept] == [6.7e-4, -2e-5]           # refitted from where the fit left them
    assert len(_weighty(shapes, [0.0, 0.0, 0.0])) == 3          # all zero: nothing to drop, the refits end
