"""Converged at the defaults: a pressure's tolerance scaled by what it stores (oil that has given
way stores β/β_eff times the volume per pascal), the circuit's `solver:` section, and the check
that reruns at a tenth of every tolerance. Truth here is a volume balance worked out by hand."""
import math

import numpy as np
import pytest
import yaml

from hydrolib.analyses.convergence import convergence_check
from hydrolib.analyses.metrics import evaluate, read_metrics
from hydrolib.api import load_model
from hydrolib.read.circuit import CircuitErrors
from hydrolib.solve.simulate import simulate, solver_options

from .conftest import CIRCUITS

HERE = CIRCUITS.parent / "tests" / "circuits"
Q = 6e-5          # m³/s drawn out, then put back
V = 1e-3          # m³
BETA = 1e9        # Pa
P0 = 10e5         # Pa

DRAIN_REFILL = f"""
name: drain_refill
fluid: {{bulk_modulus: {BETA:g} Pa, effects: {{cavitation: {{}}}}}}
components:
  source: {{type: flow_source}}
  volume: {{type: volume, volume: {V * 1e3:g} l}}
  q: {{type: profile, points: [[0 s, 0], [0.01 s, {-Q:g}], [1 s, {-Q:g}], [1.01 s, {Q:g}], [2.5 s, {Q:g}], [2.51 s, 0]]}}
connections:
  node: [source.out, volume.a]
  cmd: [q.out, source.value]
initial:
  node: {P0 / 1e5:g} bar
metrics: {{t_end: 3 s}}
"""


def test_a_volume_drained_into_vapour_and_refilled_ends_where_its_oil_says(tmp_path):
    """60 cm³ drawn from a litre at 10 bar (it cavitates: the oil gives way, air comes out), then
    90 cm³ put back. Air and vapour return to the oil as the pressure rises (equilibrium), so the
    net 30 cm³ is all that the liquid holds at the end: p = p0 + β·30 cm³/V = 310 bar. The default
    pressure tolerance (10 Pa) could not see the vapour volume (at β_eff = 1e-6 β, a pascal is
    1 cm³): it ended 0.6 bar low; weighted by what the pressure stores, within 0.01 bar."""
    path = tmp_path / "drain.yaml"
    path.write_text(DRAIN_REFILL)
    model, values = load_model(path, {})
    sol = simulate(model, None, values)
    assert sol["node.p"].min() < -0.9e5                       # it did cavitate
    net = Q * (-0.005 - 0.99 + 1.49 + 0.005)                  # the profile's area [m³]
    assert net == pytest.approx(3e-5)
    assert sol["node.p"][-1] == pytest.approx(P0 + BETA * net / V, abs=0.01e5)


def _cavitating_machine(tmp_path):
    """The two-function LS test machine with cavitation on and both lifts driven up and down by a
    sine of full command: each lowering overruns its rod side into vapour. It ends at 7.5 s, a
    quarter into a lift, when no chamber holds vapour (a vapour volume is not in the balance)."""
    raw = yaml.safe_load((HERE / "ls_two_functions.yaml").read_text())
    raw["fluid"]["effects"] = {"cavitation": {}}
    raw["components"]["u"] = {"type": "sine", "amplitude": 1, "frequency": "0.7 Hz"}
    for load in ("heavy_load", "light_load"):
        raw["components"][load]["initial_position"] = "0.5 m"
    raw["metrics"] = {"t_end": "7.5 s", "v_heavy_mean": {"kind": "mean", "signal": "v_heavy"}}
    path = tmp_path / "cav.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


def test_an_ls_machine_with_cavitation_balances_its_oil_at_the_defaults(tmp_path):
    """What the pump draws from the tank, less what comes back, is what the cylinders' rods took
    in, (A_p − A_r)·Δs each, plus what the nets' oil compressed: within 1 % of the pump's volume."""
    model, values = load_model(_cavitating_machine(tmp_path), {})
    sol = simulate(model, None, values)
    assert min(sol["heavy_rod.p"].min(), sol["light_rod.p"].min()) < -0.8e5   # it cavitates
    t = sol.t
    pumped = np.trapezoid(sol["pump.flow"], t)
    drawn = np.trapezoid(sol["suction.q"], t)                 # out of the tank, into the machine
    rods = 0.0
    for name, dp, dr in (("heavy", 0.100, 0.056), ("light", 0.080, 0.045)):
        s = sol[f"{name}_mech.s"]
        rods += math.pi / 4 * dr ** 2 * (s[-1] - s[0])        # (A_p − A_r) = the rod's area
    stored = 0.0
    for net, vol in (("gallery", 0.5e-3), ("load_sense", 0.5e-3)):
        stored += vol / 1.2e9 * (sol[f"{net}.p"][-1] - sol[f"{net}.p"][0])
    for name, dp, dr, v0p, v0r in (("heavy", 0.100, 0.056, 0.4e-3, 0.4e-3), ("light", 0.080, 0.045, 0.3e-3, 0.3e-3)):
        s = sol[f"{name}_mech.s"]
        for side, v_of in (("piston", lambda x: v0p + math.pi / 4 * dp ** 2 * x),
                           ("rod", lambda x: v0r + (math.pi / 4 * (dp ** 2 - dr ** 2)) * (1.0 - x))):
            p = sol[f"{name}_{side}.p"]
            stored += (v_of(s[-1]) * p[-1] - v_of(s[0]) * p[0]) / 1.2e9
    assert drawn == pytest.approx(rods + stored, abs=0.01 * pumped)


@pytest.mark.parametrize("name", sorted(p.stem for p in CIRCUITS.glob("*.yaml")))
def test_a_tenth_of_every_tolerance_moves_no_metric_by_one_percent(name):
    model, values = load_model(CIRCUITS / f"{name}.yaml", {})
    metrics = read_metrics(model)
    if not metrics:
        pytest.skip(f"{name} declares no metric")
    options = solver_options(model)
    found = evaluate(simulate(model, None, values, options=options), metrics)
    check = convergence_check(model, values, None, options, metrics, found)
    assert check["worst_change"] < 0.01, check["warnings"]
    assert not check["warnings"]


def test_the_check_says_when_a_run_is_not_converged(tmp_path):
    """The crane at the coarsest tolerances a circuit may ask (rtol 1e-2, pressures to 10 bar, steps
    up to 1 s): its oscillation O moves by more than 1 % at a tenth of them, and the check says so."""
    path = tmp_path / "coarse.yaml"
    path.write_text((CIRCUITS / "crane.yaml").read_text() + "solver: {rtol: 1e-2, atol: {pressure: 10 bar}, h_max: 1 s}\n")
    model, values = load_model(path, {})
    metrics = read_metrics(model)
    options = solver_options(model)
    assert options.rtol == 1e-2 and options.h_max == 1.0
    assert model.layout.atol[model.layout.state_index["piston_side.p"]] == 1e6
    found = evaluate(simulate(model, None, values, options=options), metrics)
    check = convergence_check(model, values, None, options, metrics, found)
    assert check["worst"] == "oscillation" and check["worst_change"] > 0.01
    assert any("'oscillation'" in w and "not converged" in w for w in check["warnings"])


def test_the_solver_section_sets_the_output_rate(tmp_path):
    text = (CIRCUITS / "meter_out.yaml").read_text() + "solver: {output_rate: 50 Hz, h_max: 0.01 s}\n"
    path = tmp_path / "m.yaml"
    path.write_text(text)
    model, values = load_model(path, {})
    sol = simulate(model, 2.0, values)
    assert np.allclose(np.diff(sol.t), 0.02) and sol.t[-1] == 2.0


@pytest.mark.parametrize("body, words", [
    ("{rtol: 1e-7, atoll: {pressure: 1 Pa}}", "did you mean 'atol'"),
    ("{atol: {presure: 1 Pa}}", "did you mean 'pressure'"),
    ("{atol: {pressure: 1 mm}}", "pressure"),
    ("{output_rate: 100 bar}", "output_rate"),
    ("{rtol: 0.5}", "rtol must lie in"),
    ("[rtol]", "solver is a mapping"),
])
def test_a_wrong_solver_section_is_refused_at_its_line(tmp_path, body, words):
    path = tmp_path / "m.yaml"
    path.write_text((CIRCUITS / "meter_out.yaml").read_text() + f"solver: {body}\n")
    with pytest.raises(CircuitErrors, match=words) as exc:
        load_model(path, {})
    assert "m.yaml:" in str(exc.value)
