"""Calibration judged across operating points (issue 28): with three records or more an effect is
taken only if, fitted on the others, it predicts each record left out, and the classical law's fit
is reported beside the result. The records are written here from the physical description of a
seal bench (own formulas: F = A·p + F_c(p)·clip(ṡ/v_0, ±1), the chamber held at p, the rod
driven by a sine), with an O-ring's friction growing as √p, not by hydrolib's kernels."""
import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from cli.main import app

from .conftest import CIRCUITS

BORE = 25.1e-3             # m
V0 = 3e-3                  # m/s, the friction's transition speed
AMP = 4.0                  # N at 1 bar: F_c = 4 N·√(p/1 bar)


def seal_record(path, p_bar: float, seed: int, t_end: float = 8.0):
    """One record at p_bar: 100 Hz, s = 15 mm·sin(2π·0.4 t), white noise of 0.05 N on F."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, t_end, 0.01)
    s = 15e-3 * np.sin(2 * math.pi * 0.4 * t)
    s_dot = 15e-3 * 2 * math.pi * 0.4 * np.cos(2 * math.pi * 0.4 * t)
    p = np.full_like(t, p_bar * 1e5)
    f = math.pi / 4 * BORE ** 2 * p + AMP * math.sqrt(p_bar) * np.clip(s_dot / V0, -1.0, 1.0)
    f += rng.normal(0.0, 0.05, t.size)
    rows = "\n".join(f"{a:.3f},{b * 1e3:.5f},{c / 1e5:.5f},{d:.5f}" for a, b, c, d in zip(t, s, p, f))
    path.write_text("time [s],s [mm],p [bar],F [N]\n" + rows + "\n")
    return path


def test_a_square_root_pressure_law_is_taken_across_records_and_predicts_a_fourth(tmp_path):
    files = [seal_record(tmp_path / f"seal_{p}bar.csv", p, seed) for seed, p in enumerate((1, 4, 7))]
    r = CliRunner().invoke(app, ["calibrate", str(CIRCUITS / "seal_friction.yaml"), *map(str, files),
                                 "--out", str(tmp_path / "cal"), "--json", str(tmp_path / "cal.json")])
    assert r.exit_code == 0, r.output
    cal = json.loads((tmp_path / "cal.json").read_text())
    taken = [s["effect"] for s in cal["selected"]]
    assert taken[0] == "pressure_law", taken
    n = cal["selected"][0]["params"]["cylinder.pressure_law.exponent"]["value"]
    assert n == pytest.approx(0.5, abs=0.1)                            # the √p it was made with
    law = next(c for c in cal["candidates"] if c["effect"] == "pressure_law" and c["accepted"])
    assert set(law["held_out_records"]) == {f.stem for f in files}     # each record left out in turn
    assert all(v["with"] < v["without"] for v in law["held_out_records"].values())
    assert law["held_out_records_stalled"] == []      # clean data of this very law: every refit converges
    # a candidate never put to the records' check says so in both keys (null), not an empty list
    assert all((c["held_out_records"] is None) == (c["held_out_records_stalled"] is None) for c in cal["candidates"])
    assert any(c["held_out_records_stalled"] is None for c in cal["candidates"])
    # the hand fit (eq. 8-9, C_p linear in the load) beside it, on the same records
    assert cal["hand_fit"] and cal["hand_fit"]["error"]["signals"]["F"]["rms"] > cal["error_after"]["signals"]["F"]["rms"]
    assert "beside the hand fit" in r.output
    # a pressure it never saw: 2.5 bar, predicted by the calibrated circuit, within 0.15 N
    new = seal_record(tmp_path / "seal_2.5bar.csv", 2.5, 9)
    r = CliRunner().invoke(app, ["compare", cal["calibrated_circuit"], str(new), "--out", str(tmp_path / "cmp"),
                                 "--json", str(tmp_path / "cmp.json")])
    assert r.exit_code == 0, r.output
    assert json.loads((tmp_path / "cmp.json").read_text())["signals"]["F"]["rms"] < 0.15


def test_the_verdict_says_why_an_effect_that_passed_the_held_out_checks_was_not_taken():
    """Two laws that both lower the error on held-out blocks and on left-out records: the one that
    predicts the left-out records better is taken, and the verdict says that of the other, not that
    it failed the blocks (it said so before, with the numbers showing the opposite)."""
    from types import SimpleNamespace

    from hydrolib.analyses.calibrate.candidates import Candidate, Trial
    from hydrolib.analyses.calibrate.run import verdict

    def trial(effect, records, accepted):
        t = Trial(Candidate("cylinder", "cylinder", effect, ()), None, 0.0, -300.0, 1, accepted=accepted)
        t.held_out, t.held_out_records = (6.0e7, 1.6e7), records
        return t
    won = trial("pressure_friction", {"a": (9.0, 2.0), "b": (9.0, 3.0), "c": (9.0, 1.0)}, True)
    lost = trial("pressure_law", {"a": (9.0, 2.5), "b": (9.0, 3.0), "c": (9.0, 1.5)}, False)
    lost.held_out_stalled = ["a"]     # not what decided it (it passed, and the other predicted better)
    sel = SimpleNamespace(trials_=[won, lost], selected_=[won.candidate], white_after_=None, model=None)
    e = {"total_nrmse": 0.01, "signals": {"F": {"nrmse": 0.01, "rms": 1.0, "unit": "N"}}}
    text = verdict(sel, e, e)
    assert "cylinder.pressure_law also lowered the error on held-out time blocks and on the records left " \
           "out, but cylinder.pressure_friction predicted those records better (6 against 7)" in text
    assert "not the error on the other half" not in text
    assert "evaluation limit" not in text


def test_a_record_whose_refit_stops_at_its_limit_is_named_in_the_json_and_the_verdict(tmp_path, monkeypatch):
    """A leave-one-record-out refit that stops at its evaluation limit predicts from wherever it
    stopped (on the O-ring bench such a refit decided one fold, and the last bit of tanh flipped it):
    the records it concerns are named beside the check, in calibration.json and in the verdict. The
    refit of the model fitted without the 4 bar record is made to stop here (its success taken away)."""
    import dataclasses

    import hydrolib.analyses.calibrate.heldout as heldout
    files = [seal_record(tmp_path / f"seal_{p}bar.csv", p, seed) for seed, p in enumerate((1, 4, 7))]
    real = heldout.fit

    def stalls_without_4bar(res, **kw):
        got = real(res, **kw)
        fitted_on = {e.name for e in res.experiments}
        return dataclasses.replace(got, success=False) if fitted_on == {"seal_1bar", "seal_7bar"} else got
    monkeypatch.setattr(heldout, "fit", stalls_without_4bar)
    r = CliRunner().invoke(app, ["calibrate", str(CIRCUITS / "seal_friction.yaml"), *map(str, files),
                                 "--out", str(tmp_path / "cal"), "--json", str(tmp_path / "cal.json")])
    assert r.exit_code == 0, r.output
    cal = json.loads((tmp_path / "cal.json").read_text())
    law = next(c for c in cal["candidates"] if c["effect"] == "pressure_law" and c["accepted"])
    assert law["held_out_records_stalled"] == ["seal_4bar"]
    assert all(c["held_out_records_stalled"] in (None, [], ["seal_4bar"]) for c in cal["candidates"])
    words = " ".join(cal["verdict"].split())
    assert "stopped at their evaluation limit before converging: cylinder.pressure_law (seal_4bar left out)" in words


def test_effects_that_cannot_reach_the_force_are_named_and_not_tried(tmp_path):
    """On the seal bench the data impose the chamber pressure and the rod's motion, so air in the oil,
    cavitation and leakage across the piston (which act through the chamber pressures) cannot move
    the rod force: they are named as not tried, and neither fitted nor paired. The friction
    effects, which do act, are tried."""
    files = [seal_record(tmp_path / f"seal_{p}bar.csv", p, seed) for seed, p in enumerate((1, 4))]
    r = CliRunner().invoke(app, ["calibrate", str(CIRCUITS / "seal_friction.yaml"), *map(str, files),
                                 "--out", str(tmp_path / "cal"), "--json", str(tmp_path / "cal.json")])
    assert r.exit_code == 0, r.output
    cal = json.loads((tmp_path / "cal.json").read_text())
    dead = {"fluid.entrained_air", "fluid.cavitation", "cylinder.leakage"}
    assert set(cal["inert"]) == dead
    tried = {f"{c['component']}.{c['effect']}" for c in cal["candidates"]}
    assert not tried & dead
    assert {"cylinder.viscous_friction", "cylinder.stribeck", "cylinder.direction_friction"} <= tried
    assert "Not tried: " in cal["verdict"] and "no compared output" in cal["verdict"]


def test_a_seal_declared_with_a_smooth_transition_gives_the_tanh_law_and_the_ramp_at_its_limits(tmp_path):
    """transition: tanh (the bundled seal bench's) gives F = A·p + F_s·tanh(ṡ/v_0), written here, on
    a driven rod; transition: ramp (eq. 8, the default) gives F_s·clip(ṡ/v_0, ±1). Both are ±F_s
    once |ṡ| ≫ v_0 and rise as F_s·ṡ/v_0 from rest."""
    import re as _re

    from hydrolib.analyses.calibrate.data import load_experiments
    from hydrolib.analyses.calibrate.compare import predict
    from hydrolib.loading import load_model
    rec = seal_record(tmp_path / "seal.csv", 3.0, 0)
    text = (CIRCUITS / "seal_friction.yaml").read_text()
    for law, shape in (("tanh", np.tanh), ("ramp", lambda x: np.clip(x, -1.0, 1.0))):
        path = tmp_path / f"{law}.yaml"
        path.write_text(_re.sub(r"transition: tanh", f"transition: {law}", text))
        model = load_model(path)[0]
        exp = load_experiments(model, [rec])[0]
        pred, _ = predict(model, exp, model.theta())
        d = np.genfromtxt(rec, delimiter=",", names=True)
        v = exp.inputs["v"][1]                       # the speed the circuit is driven by
        area = math.pi / 4 * 25e-3 ** 2
        f_s, v0 = 5.0, 1e-3                          # the file's static friction and v_0
        own = area * d["p_bar"] * 1e5 + f_s * shape(v / v0)   # the drive runs the laser's s inwards:
        assert np.max(np.abs(pred["F"] - own)) < 1e-6 * np.max(np.abs(own))   # orientation -1 in the file
        fast = np.abs(v) > 20 * v0
        assert np.allclose(np.abs(pred["F"][fast] - area * d["p_bar"][fast] * 1e5), f_s, atol=1e-6)
        slow = np.abs(v) < v0                        # from rest both rise as F_s·ṡ/v_0 (tanh x = x − x³/3 …)
        assert slow.sum() > 5
        x = v[slow] / v0
        assert np.all(np.abs(pred["F"][slow] - area * d["p_bar"][slow] * 1e5 - f_s * x) <= f_s * np.abs(x) ** 3 / 3 + 1e-6)
