"""Measured inputs are measurements too (issue 28): the CBV bench of tests/independent.py (the
reference page's model, written there with its own formulas and solver) with white noise on the
flow meter (0.3 l/min) and on the two pressure sensors that drive the model (0.3 bar), beside the
0.3 bar of the p2 sensor. The model is right; its inputs are noisy. Before this, calibration took
four effects that are not there (p2 at 2.3 σ): the closed volume integrates the flow meter's noise
into a pressure several bar off, and the pilot pressure's noise passes into p2 times the pilot ratio."""
import numpy as np
import pytest

from hydrolib.analyses.calibrate.data import load_experiments
from hydrolib.analyses.calibrate.inputs import (account_for_input_noise, input_noise_json, input_noise_words, smooth,
                                      smoothing_weight)
from hydrolib.analyses.calibrate.run import run_calibration, sigmas
from hydrolib.loading import load_model

from .conftest import CIRCUITS, ROOT
from .independent import cbv_bench_run

NOISE = (0.3, 0.3)   # l/min on Q, bar on p1 and p3


def _calibrate(tmp_path, seed, **kw):
    data = cbv_bench_run(tmp_path / "bench.csv", seed=seed, noise=0.3, input_noise=NOISE, **kw)
    return run_calibration(CIRCUITS / "cbv_bench.yaml", [data], {}, lambda n: tmp_path / "out")


@pytest.mark.parametrize("seed", [0, 1, 6])
def test_clean_bench_driven_by_noisy_measured_inputs_gets_no_effect(tmp_path, seed):
    """Seed 6 took entrained air (then cavitation-like: NRMSE 0.00239 -> 0.00233) before an effect
    had to explain more than the inputs' noise leaves: there the measured flow's noise drains the
    closed volume to the oil's vapour pressure in the model, where the smoothed replicas cannot
    move it (their spread 0.06 bar against a 2 bar error), and the residual that is left is slow,
    so not white, though at the sensor's and the inputs' noise together."""
    r = _calibrate(tmp_path, seed)
    assert r["selected"] == [], r["verdict"]
    assert r["fit"]["spring_stiffness"]["value"] == pytest.approx(260.0, rel=0.01)
    assert r["error_after"]["signals"]["p2"]["rms"] < 1.15 * 0.3
    report = r["input_noise"]["bench"]
    got = {n: d["noise"]["value"] for n, d in report["inputs"].items()}
    assert got == pytest.approx({"Q": 0.3, "p1": 0.3, "p3": 0.3}, rel=0.1)   # each sensor's σ, found
    assert report["reach"]["p2"]["before_smoothing"] > 3 * 0.3                  # what the noise did
    # the closed volume before the valve cracks (Q ramps from 1 s, the valve opens near 1.3 s)
    first = report["left_out"]["p2"][0]
    assert first[0] < 0.2 and 1.2 < first[1] < 1.8, report["left_out"]
    assert "the inputs the model is driven by are noisy" in r["verdict"]
    took = r["timings_s"]                  # what each phase took, for the user waiting on it
    assert {"data, noise and sensors", "declared fit", "round 1", "figures and files"} <= set(took)
    assert all(v >= 0.0 for v in took.values()) and took["data, noise and sensors"] > 0.0


@pytest.mark.parametrize("gain", [0.2, 0.1])
def test_an_effect_is_still_found_through_noisy_inputs(tmp_path, gain):
    """Down to a flow force that leaves the declared fit at 1.2 times the sensor's noise."""
    r = _calibrate(tmp_path, 0, flow_force=gain)
    assert [s["effect"] for s in r["selected"]] == ["flow_force"], r["verdict"]
    assert r["fit"]["cbv.flow_force.gain"]["value"] == pytest.approx(gain, rel=0.2)
    if gain == 0.1:           # a small one: the declared fit leaves only about 1.2 σ
        assert r["error_before"]["signals"]["p2"]["rms"] < 1.35 * 0.3


def test_noise_free_inputs_are_left_as_they_are(tmp_path):
    data = cbv_bench_run(tmp_path / "bench.csv", seed=0)     # only p2 noisy, as before
    r = run_calibration(CIRCUITS / "cbv_bench.yaml", [data], {}, lambda n: tmp_path / "out")
    assert r["input_noise"] == {} and r["selected"] == []


def test_the_smoother_keeps_a_line_and_takes_away_only_the_noise():
    t = np.arange(0.0, 45.0, 0.01)
    line = 3.0 + 2.0 * t
    np.testing.assert_allclose(smooth(line, 1e8), line, rtol=1e-6)   # no second difference: no penalty
    rng = np.random.default_rng(5)
    truth = 100.0 * np.clip((t - 1.0) / 20.0, 0.0, 1.0) - 100.0 * np.clip((t - 23.0) / 20.0, 0.0, 1.0)
    x = truth + rng.normal(0.0, 0.3, t.size)
    z = smooth(x, smoothing_weight(x, 0.3))
    assert np.sqrt(np.mean((x - z) ** 2)) == pytest.approx(0.3, rel=0.05)    # it takes away the noise
    assert np.sqrt(np.mean((z - truth) ** 2)) < 0.3 / 4                     # and keeps the ramps
    flat = 25.0 + rng.normal(0.0, 0.3, t.size)
    assert np.abs(smooth(flat, smoothing_weight(flat, 0.3)) - 25.0).max() < 0.05


def test_white_scatter_of_a_real_pressure_sensor_is_left_alone():
    """The real O-ring records: the pressure sensor's noise reaches the force by ~0.2 N, ten times
    the force's own noise, but as white scatter that averages out (its lasting part ~1 σ): the
    inputs are not smoothed and nothing leaves the fit."""
    model, _ = load_model(CIRCUITS / "seal_friction.yaml")
    exps = load_experiments(model, [ROOT / "tests" / "data" / "seal_friction" / f"oring_{p}bar.csv" for p in (1, 5)])
    new, report = account_for_input_noise(model, exps, sigmas(model, exps, {}))
    assert report == {} and all(a is b for a, b in zip(new, exps))


def test_an_input_sampled_at_an_unsteady_rate_is_left_as_measured_and_said(tmp_path):
    """The smoother counts samples, not seconds: with a stretch of the flow meter's samples missing,
    Q is not smoothed, and the report and the verdict say why."""
    data = cbv_bench_run(tmp_path / "bench.csv", seed=0, noise=0.3, input_noise=NOISE)
    lines = data.read_text().splitlines()
    rows = [r.split(",") for r in lines[1:]]
    for r in rows[2000:2100]:
        r[1] = ""                                    # 1 s of Q missing
    data.write_text("\n".join([lines[0]] + [",".join(r) for r in rows]) + "\n")
    model, _ = load_model(CIRCUITS / "cbv_bench.yaml")
    exps = load_experiments(model, [data])
    new, report = account_for_input_noise(model, exps, sigmas(model, exps, {}))
    assert report["bench"]["unsteady"] == ["Q"] and report["bench"]["inputs"]["Q"]["smoothing_weight"] == 0.0
    assert np.array_equal(new[0].inputs["Q"][1], exps[0].inputs["Q"][1])           # Q as measured
    assert not np.array_equal(new[0].inputs["p3"][1], exps[0].inputs["p3"][1])     # p3 smoothed
    words = input_noise_words(input_noise_json(model, report))
    assert "Q are sampled at an unsteady rate" in words
