"""Calibration on data hydro did not make (issue 12): small models written in tests/independent.py
from the physical description, with their own formulas, regularisation and solver. For each
catalogue effect that applies, on two noise seeds: that effect is selected, alone, its parameter
recovered within 20 %, the error falls to the noise; data without an effect get none."""
import math

import pytest

from hydrolib.analyses.calibrate.run import run_calibration

from .conftest import CIRCUITS, ROOT
from .independent import BAR, cbv_bench_run, crane_run, orifice_lift_run

BENCH = [  # (effect, kwargs of the independent model, qualified parameter, its true value in the JSON unit)
    (None, {}, None, None),
    ("flow_force", {"flow_force": 0.2}, "cbv.flow_force.gain", 0.2),
    ("hysteresis", {"band": 10 * BAR}, "cbv.hysteresis.band", 10.0),            # bar
]
LIFT = [
    (None, {}, None, None),
    ("viscous_friction", {"viscous": 2e4}, "cylinder.viscous_friction.coefficient", 2e4),   # N·s/m
    ("leakage", {"leakage": 2e-12}, "cylinder.leakage.coefficient", 2e-12 * 6e4 * 1e5),   # l/min/bar
    # this experiment resolves the air fraction to about ±0.001 (its standard error): 1 % is found
    # on every seed but recovered within 20 % on 3 of 4; 2 % on all
    ("entrained_air", {"air": 0.02}, "fluid.entrained_air.air_fraction", 0.02),
    ("pressure_friction", {"c_p": 0.03}, "cylinder.pressure_friction.coefficient", 0.03),
    # the catalogue's own Stribeck law, 2 kN·exp(−(v/20 mm/s)²), seen as the load breaks away
    ("stribeck", {"gaussian": (2000.0, 0.02)}, "cylinder.stribeck.breakaway", 2.0),           # kN
]


def _check(r, effect, name, truth):
    got = [s["effect"] for s in r["selected"]]
    assert got == ([effect] if effect else []), (got, r["verdict"])
    if name:    # cavitation has no parameter to recover: found or not
        assert r["fit"][name]["value"] == pytest.approx(truth, rel=0.2), r["fit"][name]
    for sig, e in r["error_after"]["signals"].items():    # at the noise (0.5 bar, 0.5 mm)
        assert e["rms"] < 1.15 * r["noise"][sig]["value"] + 0.05, (sig, e)
    assert r["reaches_noise"]
    assert all(isinstance(s["indistinguishable_from"], list) for s in r["selected"])
    assert all(math.isfinite(v["value"]) for v in r["fit"].values())
    for s in r["selected"]:     # the true effect's evidence does not hang on a few parts of the record
        assert s["inclusion_probability"] >= 0.9, s
    for c in r["candidates"]:   # what was taken also predicts the time blocks it was not refitted on
        if c["accepted"]:
            assert c["held_out_rss"]["with"] < c["held_out_rss"]["without"], c


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("effect, kw, name, truth", BENCH, ids=[b[0] or "no_effect" for b in BENCH])
def test_independent_cbv_bench_ramped_up_and_down(tmp_path, effect, kw, name, truth, seed):
    data = cbv_bench_run(tmp_path / "bench.csv", seed=seed, **kw)
    r = run_calibration(CIRCUITS / "cbv_bench.yaml", [data], {}, lambda n: tmp_path / "out")
    _check(r, effect, name, truth)
    assert r["fit"]["spring_stiffness"]["value"] == pytest.approx(260.0, rel=0.02)   # k_s of the data


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("effect, kw, name, truth", LIFT, ids=[b[0] or "no_effect" for b in LIFT])
def test_independent_loaded_cylinder_with_an_orifice(tmp_path, effect, kw, name, truth, seed):
    data = orifice_lift_run(tmp_path / "lift.csv", seed=seed, **kw)
    r = run_calibration(ROOT / "tests" / "circuits" / "orifice_lift.yaml", [data], {}, lambda n: tmp_path / "out")
    _check(r, effect, name, truth)
    assert r["fit"]["feed.flow_coefficient"]["value"] == pytest.approx(1.2e-7, rel=0.02)


@pytest.mark.parametrize("seed", [0, 1])
def test_a_stribeck_like_friction_is_traced_to_the_cylinder(tmp_path, seed):
    """Extra friction decaying exponentially with speed (not the catalogue's Gaussian): what is
    taken is the cylinder's friction, never air or a valve effect, and the error falls to the noise."""
    data = orifice_lift_run(tmp_path / "lift.csv", seed=seed, breakaway=(3000.0, 0.02))
    r = run_calibration(ROOT / "tests" / "circuits" / "orifice_lift.yaml", [data], {}, lambda n: tmp_path / "out")
    assert r["selected"] and all(s["component"] == "cylinder" for s in r["selected"]), r["verdict"]
    assert r["reaches_noise"], r["error_after"]


@pytest.mark.parametrize("seed", [0, 1])
def test_a_friction_law_outside_the_catalogue_becomes_a_sparse_term(tmp_path, seed):
    """A drag k·v·|v| (k = 5e5 N·s²/m²) that no catalogue effect has, offered only the cylinder's
    dictionary of shapes: the sum taken is led by the square-of-speed shape at k·(0.1 m/s)² = 5 kN
    (within 20 %), it predicts the held-out time blocks, the error falls to the noise, the verdict
    says it is outside the catalogue, and the calibrated circuit runs as is to the same error."""
    from hydrolib.analyses.calibrate.run import run_compare
    data = orifice_lift_run(tmp_path / "lift.csv", seed=seed, drag=5e5)
    r = run_calibration(ROOT / "tests" / "circuits" / "orifice_lift.yaml", [data], {}, lambda n: tmp_path / "out",
                        effects=["friction_terms"])
    term = r["new_term"]
    assert term["accepted"] and [s["effect"] for s in r["selected"]] == ["friction_terms"], r["verdict"]
    sizes = {k: abs(v["value"]) for k, v in term["terms"].items()}
    assert max(sizes, key=sizes.get) == "quadratic"
    assert term["terms"]["quadratic"]["value"] == pytest.approx(5.0, rel=0.2)          # kN at 0.1 m/s
    assert term["held_out_rss"]["with"] < term["held_out_rss"]["without"]
    assert r["reaches_noise"] and "no catalogue effect describes" in r["verdict"]
    assert any(f.endswith("new_term.png") for f in r["figures"])
    again = run_compare(r["calibrated_circuit"], [data], {}, lambda n: tmp_path / "compare")
    assert again["total_nrmse"] == pytest.approx(r["error_after"]["total_nrmse"], rel=0.02)


EFFECTS_BOTH_WAYS = {   # the independent model's effect -> hydro's switch and parameter at the same value
    "none": ({}, {}),
    "deadband": ({"overlap": 0.04}, {"dcv.deadband.on": 1.0, "dcv.deadband.extra_overlap": 0.04}),
    "hose resistance": ({"hose": 4e8}, {"line_volume.resistance.on": 1.0, "line_volume.resistance.coefficient": 4e8}),
    "cbv flow force": ({"flow_force": 0.2}, {"cbv.flow_force.on": 1.0, "cbv.flow_force.gain": 0.2}),
    "cbv spool friction": ({"band": 10e5}, {"cbv.hysteresis.on": 1.0, "cbv.hysteresis.band": 10e5}),
    # a seal 2 kN harder extending than retracting is hydro's Δ = 1 kN (half the difference)
    "uneven seal": ({"uneven": 2000.0}, {"cylinder.direction_friction.on": 1.0,
                                         "cylinder.direction_friction.difference": 1000.0}),
    # oil that cannot hold tension, written as a vapour volume that takes the flow at the vapour
    # pressure (hydro: a bulk modulus that gives way there); without it hydro is 6-9 bar off
    "cavitation": ({"cavitation": True}, {"fluid.cavitation.on": 1.0}),
}


@pytest.mark.parametrize("effect", list(EFFECTS_BOTH_WAYS))
def test_the_independent_crane_is_hydros_crane(tmp_path, effect):
    """The crane of the reference page written again in tests/independent.py (own formulas, LSODA)
    and hydro's circuits/crane.yaml agree to a twentieth of the sensor noise, damped and oscillating,
    also with a 4 % larger spool overlap, a 4e8 Pa·s/m³ hose, a CBV flow force or CBV spool friction
    (a 10 bar band) switched on in both (each moves some pressure by 7-220 bar)."""
    import numpy as np

    from hydrolib.api import load_model
    from hydrolib.solve.simulate import simulate
    kw, switched = EFFECTS_BOTH_WAYS[effect]
    for psi, cv in ((1.5, 0.85e-6), (3.0, 2e-6)) if effect == "none" else ((1.5, 0.85e-6), (5.0, 0.7e-6)):
        path = crane_run(tmp_path / f"crane_{psi}.csv", psi=psi, cv_bt=cv, noise=(0.0, 0.0), **kw)
        d = np.genfromtxt(path, delimiter=",", names=True)
        model, values = load_model(CIRCUITS / "crane.yaml", {"psi": str(psi), "cv_bt": str(cv)})
        sol = simulate(model, values={**values, **switched})
        for name in ("p1", "p2", "p3"):
            assert np.abs(np.interp(d["time_s"], sol.t, sol[name]) / 1e5 - d[f"{name}_bar"]).max() < 0.1, (psi, name)
        assert np.abs(np.interp(d["time_s"], sol.t, sol["s"]) * 1e3 - d["s_mm"]).max() < 0.05


# The CBV's flow force and hysteresis are traced on the independent CBV bench below, and in the
# crane at three designs by bench/bench_calibrate_independent.py (its README table): not again here
# (55 s of CI)
@pytest.mark.parametrize("effect, kw, name, truth", [
    (None, {}, None, None),
    ("entrained_air", {"air": 0.015}, "fluid.entrained_air.air_fraction", 0.015),
    ("deadband", {"overlap": 0.04}, "dcv.deadband.extra_overlap", 0.04),
    ("resistance", {"hose": 4e8}, "line_volume.resistance.coefficient", 4e8),
    ("direction_friction", {"uneven": 2000.0}, "cylinder.direction_friction.difference", 1.0),   # kN
    ("cavitation", {"cavitation": True}, None, None),
], ids=["no_effect", "entrained_air", "deadband", "resistance", "direction_friction", "cavitation"])
def test_independent_crane_cycle_at_the_issue_design(tmp_path, effect, kw, name, truth):
    """The issue's case: the crane at ψ = 1.5, Cv_BT = 0.85e-6 (O ≈ 12 000 bar²·s: it oscillates
    while lowering) from the independent model, 0.5 bar and 0.5 mm noise. With 1.5 % free air the
    air is found alone and recovered within 20 % (the scan before the local fit); so are a spool
    whose edges all overlap 14 % where 10 % is declared, a 4e8 Pa·s/m³ hose, a CBV flow force
    K_f = 0.2, CBV spool friction of a 10 bar band, a seal 2 kN harder extending, and oil that
    cannot hold tension (the rod side dips to -9 bar in hydro without cavitation, -0.4 bar in the
    data); without an effect, nothing."""
    data = crane_run(tmp_path / "crane.csv", **kw)
    r = run_calibration(CIRCUITS / "crane.yaml", [data], {"psi": "1.5", "cv_bt": "0.85e-6"}, lambda n: tmp_path / "out")
    _check(r, effect, name, truth)


@pytest.mark.parametrize("seed", [0, 1])
def test_a_leak_outside_the_catalogue_becomes_a_sparse_flow_term(tmp_path, seed):
    """A leak through a short gap, k·√p (k = 2e-8 m³/s/√Pa), offered only the cylinder's dictionary
    of leakage shapes: a sum is taken that is a flow across the piston, not a friction; at the
    pressure the run holds while lifting it leaks what the data's leak does (within 10 %); it
    predicts the held-out time blocks and the error falls to the noise. (Over 31-35 bar the data
    cannot tell a root from a line; the magnitude is what they fix.)"""
    import numpy as np

    from hydrolib.components.cylinder import LEAKAGE_TERMS, leakage_terms
    k = 2e-8
    data = orifice_lift_run(tmp_path / "lift.csv", seed=seed, root_leak=k)
    r = run_calibration(ROOT / "tests" / "circuits" / "orifice_lift.yaml", [data], {}, lambda n: tmp_path / "out",
                        effects=["leakage_terms"])
    term = r["new_term"]
    assert term["accepted"] and [s["effect"] for s in r["selected"]] == ["leakage_terms"], r["verdict"]
    assert term["component"] == "cylinder" and "leakage outside the catalogue" in r["verdict"]
    d = np.genfromtxt(data, delimiter=",", names=True)
    moving = np.gradient(d["s_mm"], d["time_s"]) > 5.0             # lifting faster than 5 mm/s
    p = float(np.median(d["p_bar"][moving])) * 1e5
    c = [term["terms"][n]["value"] / 6e4 if n in term["terms"] else 0.0 for n, _ in LEAKAGE_TERMS]   # l/min → m³/s
    assert leakage_terms(p, 0.05, 0.005, c, 0) == pytest.approx(k * np.sqrt(p), rel=0.1)
    assert term["held_out_rss"]["with"] < term["held_out_rss"]["without"]
    assert r["reaches_noise"]


@pytest.mark.parametrize("seed", [0, 1])
def test_a_seat_leak_is_traced_to_the_cbv_as_a_sparse_flow_term(tmp_path, seed):
    """The CBV bench with a laminar leak past the seat, 6.7e-12 m³/s/Pa (4.02 l/min at 100 bar),
    which no catalogue effect has, with the whole catalogue: what is taken is the CBV's flow
    dictionary, led by the closed-seat leak at its true size (within 10 %), with a lower held-out
    error and the error at the noise; a bypass, which the data cannot tell from it, is named beside
    it; the calibrated circuit runs as is to the same error."""
    from hydrolib.analyses.calibrate.run import run_compare
    data = cbv_bench_run(tmp_path / "bench.csv", seed=seed, seat_leak=6.7e-12)
    r = run_calibration(CIRCUITS / "cbv_bench.yaml", [data], {}, lambda n: tmp_path / "out")
    term = r["new_term"]
    assert term["accepted"] and term["component"] == "cbv" and term["effect"] == "flow_terms", r["verdict"]
    sizes = {k: abs(v["value"]) for k, v in term["terms"].items()}
    assert max(sizes, key=sizes.get) == "seat_leak"
    assert term["terms"]["seat_leak"]["value"] == pytest.approx(6.7e-12 * 1e7 * 6e4, rel=0.1)   # l/min
    assert term["held_out_rss"]["with"] < term["held_out_rss"]["without"]
    assert r["reaches_noise"] and "cbv flow outside the catalogue" in r["verdict"]
    # a bypass of the whole valve passes the same flow wherever the valve is shut: the data cannot
    # tell, and the verdict says so, with the experiment that would
    for rival in term["indistinguishable_from"]:
        assert abs(rival["bic_above"]) < 10 and "bypass" in rival["description"]
    if term["indistinguishable_from"]:
        assert "a seat leak stops as the valve opens, a bypass does not" in r["verdict"]
    again = run_compare(r["calibrated_circuit"], [data], {}, lambda n: tmp_path / "compare")
    assert again["total_nrmse"] == pytest.approx(r["error_after"]["total_nrmse"], rel=0.02)


@pytest.mark.parametrize("seed", [0])   # seed 1 and the other designs: bench/bench_calibrate_independent.py
def test_a_notched_return_edge_is_traced_to_the_dcv_as_a_sparse_flow_term(tmp_path, seed):
    """The oscillating crane (ψ = 1.5) whose return edge B→T has a metering notch, opening
    0.15·4ξ(1 − ξ) more than its table (a third more at the lowering's opening, nothing closed or
    fully open): no catalogue effect describes it. With the whole catalogue, what is taken is the
    DCV's edge dictionary, the notch on edge AT (ISO; the paper's BT) alone, at its true size (0.15·Cv_BT·√100 bar =
    24.2 l/min) within 2 %, the error at the noise; the calibrated circuit runs as is to the same
    error."""
    from hydrolib.analyses.calibrate.run import run_compare
    data = crane_run(tmp_path / "crane.csv", seed=seed, notch=0.15)
    sets = {"psi": "1.5", "cv_bt": "0.85e-6"}
    r = run_calibration(CIRCUITS / "crane.yaml", [data], sets, lambda n: tmp_path / "out")
    term = r["new_term"]
    assert term["accepted"] and (term["component"], term["effect"]) == ("dcv", "edge_terms"), r["verdict"]
    assert [s["effect"] for s in r["selected"]] == ["edge_terms"]
    assert list(term["terms"]) == ["notch_at"]      # the paper's B→T edge: ISO's A→T
    assert term["terms"]["notch_at"]["value"] == pytest.approx(0.15 * 0.85e-6 * 1e7 ** 0.5 * 6e4, rel=0.02)   # l/min
    assert r["reaches_noise"] and "edge AT passes more part-open (a metering notch)" in r["verdict"]
    again = run_compare(r["calibrated_circuit"], [data], sets, lambda n: tmp_path / "compare")
    assert again["total_nrmse"] == pytest.approx(r["error_after"]["total_nrmse"], rel=0.02)


def test_a_pilot_ratio_bound_to_a_circuit_parameter_is_fitted_through_it(tmp_path):
    """As a new user would: `--fit cbv.pilot_ratio` on the crane, whose CBV takes `pilot_ratio: $psi`,
    on independent data of a ψ = 3.3 valve in the paper's oscillating crane (with cavitation). ψ is
    recovered, cavitation found, and the calibrated file keeps the binding, carries the fitted ψ and
    runs as is."""
    from typer.testing import CliRunner

    from cli.main import app
    from hydrolib.api import load_model
    from hydrolib.solve.simulate import simulate
    data = crane_run(tmp_path / "crane.csv", psi=3.3, cv_bt=2e-6, cavitation=True)
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["calibrate", str(CIRCUITS / "crane.yaml"), str(data), "--fit", "cbv.pilot_ratio=1:6",
                                 "--out", str(out), "--json", str(tmp_path / "c.json")])
    assert r.exit_code == 0, r.output
    import json
    c = json.loads((tmp_path / "c.json").read_text())
    assert c["fit"]["cbv.pilot_ratio"]["value"] == pytest.approx(3.3, rel=0.01)
    assert [s["effect"] for s in c["selected"]] == ["cavitation"] and c["reaches_noise"]
    text = (out / "crane.calibrated.yaml").read_text()
    assert "pilot_ratio: $psi" in text
    model, values = load_model(out / "crane.calibrated.yaml")
    assert values["psi"] == pytest.approx(c["fit"]["cbv.pilot_ratio"]["value"])
    assert simulate(model).stats["success"]


@pytest.mark.parametrize("viscous", [0.0, 2e4])
def test_an_effect_that_only_stood_in_for_a_sum_is_dropped_again(tmp_path, viscous):
    """The backward step once a sum of shapes is taken (EffectSelection._drop_stand_ins), on the
    independent loaded cylinder with pressure friction C_p = 0.03 — here in the place of the sum,
    which is never dropped — and viscous friction switched on beside it, taken in an earlier round:
    where the data have no viscous friction it is dropped, and the fit refitted without it; where
    they have 2e4 N·s/m it stays."""
    from hydrolib.api import load_model
    from hydrolib.analyses.calibrate.data import load_experiments
    from hydrolib.analyses.calibrate.fit import Residuals, fit
    from hydrolib.analyses.calibrate.residual import n_effective
    from hydrolib.analyses.calibrate.run import sigmas
    from hydrolib.analyses.calibrate.candidates import Trial, candidates
    from hydrolib.analyses.calibrate.select import EffectSelection
    from hydrolib.analyses.calibrate.spec import read_calibration_spec
    model, _ = load_model(ROOT / "tests" / "circuits" / "orifice_lift.yaml")
    exps = load_experiments(model, [orifice_lift_run(tmp_path / "lift.csv", c_p=0.03, viscous=viscous)])
    sigma, base = sigmas(model, exps, {}), read_calibration_spec(model).params
    cands = {c.effect: c for c in candidates(model, model.theta())}
    pf, visc = cands["pressure_friction"], cands["viscous_friction"]
    th = model.theta()
    for c in (pf, visc):
        th[model.layout.param_index[c.switch]] = 1.0
    res = Residuals(model, exps, base + list(pf.params) + list(visc.params), th, sigma)
    both = fit(res, starts=1)
    sel = EffectSelection(model, base, model.theta(), sigma)
    sel.experiments, sel.after_, sel.selected_ = exps, both, [pf, visc]
    sel.trials_ = [Trial(c, both, 0.0, 0.0, 1, accepted=True) for c in (pf, visc)]
    sel.term_ = sel.trials_[0]
    sel._drop_stand_ins(res, n_effective(both.segments))
    if viscous:
        assert sel.selected_ == [pf] + [visc] and not sel.trials_[1].dropped and sel.after_ is both
    else:
        assert sel.selected_ == [pf] and sel.trials_[1].dropped
        assert [p.name for p in sel.after_.params] == [p.name for p in base + list(pf.params)]
        assert sel.after_.values[-1] == pytest.approx(0.03, rel=0.05)
        assert sel.theta_after_[model.layout.param_index[visc.switch]] == 0.0
