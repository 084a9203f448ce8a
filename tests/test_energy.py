"""Where the energy goes (analyses/energy.py): each component's energy through its ports against
hand calculations (a load lowered through an orifice, a pump into its relief), and the balance on
every bundled circuit, which the compiler's power records make close to rounding."""
import math

import pytest
import yaml

from hydrolib.analyses.energy import energy_audit
from hydrolib.analyses.metrics import evaluate, read_metrics
from hydrolib.api import load_model
from hydrolib.read.circuit import CircuitErrors
from hydrolib.solve.simulate import simulate

from .conftest import CIRCUITS

G = 9.80665


def _run(path, sets=None):
    model, values = load_model(path, sets or {})
    return simulate(model, None, values)


def test_a_load_lowered_through_an_orifice_burns_its_potential_energy_there(tmp_path):
    """meter_out: at the steady speed v = Cv·√(m g/A_p)/A_p the orifice passes A_p·v at m g/A_p,
    so over a second it burns m·g·v·1 s, the load's potential energy, and that is what was given."""
    raw = yaml.safe_load((CIRCUITS / "meter_out.yaml").read_text())
    raw["phases"] = {"steady": ["2 s", "3 s"]}
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    audit = energy_audit(_run(path))
    m, cv, a_p = 2000.0, 2.0e-7, math.pi / 4 * 0.080 ** 2
    v = cv * math.sqrt(m * G / a_p) / a_p
    steady = audit["phases"]["steady"]
    assert steady["components"]["restrictor"]["loss_J"] == pytest.approx(m * G * v * 1.0, rel=0.01)
    assert steady["components"]["load"]["net_J"] == pytest.approx(-m * G * v * 1.0, rel=0.01)   # it gives it
    assert steady["supplied_J"] == pytest.approx(m * G * v * 1.0, rel=0.01)
    assert steady["components"]["restrictor"]["share"] == pytest.approx(1.0, abs=0.01)


RELIEF = """name: relief_at_full_flow
fluid: {bulk_modulus: 1.0e9 Pa}
components:
  tank: {type: tank}
  pump: {type: pump, displacement: 20 cm^3/rev, speed: 1500 rpm, volumetric_efficiency: 0.95,
         hydromechanical_efficiency: 0.9}
  line: {type: volume, volume: 0.5 l}
  relief: {type: relief_valve, crack_pressure: 150 bar, spring_stiffness: 20 bar, flow_coefficient: 2e-6 m^3/s/Pa^0.5}
connections:
  suction: [tank.t, pump.inlet, relief.T]
  out: [pump.outlet, line.a, relief.P]
phases:
  steady: [1 s, 2 s]
metrics:
  t_end: 2 s
  relief_loss: {kind: energy_loss, component: relief, window: [1 s, 2 s], doc: what the relief burns}
"""


def test_a_pump_into_its_relief_burns_p_q_there_and_its_own_losses_in_itself(tmp_path):
    """All of Q = η_v D n over the relief at the p its law gives, Cv·ξ·√p = Q with
    ξ = (p − p_cr)/k_s: the relief burns p·Q, the pump its drive D·n·p/η_hm less p·Q."""
    path = tmp_path / "r.yaml"
    path.write_text(RELIEF)
    sol = _run(path)
    d, n = 20e-6 / (2 * math.pi), 1500 * 2 * math.pi / 60
    q = 0.95 * d * n
    lo, hi = 150e5, 170e5                       # bisect the relief's law for p
    for _ in range(200):
        p = 0.5 * (lo + hi)
        lo, hi = (p, hi) if min(1.0, (p - 150e5) / 20e5) * 2e-6 * math.sqrt(p) < q else (lo, p)
    audit = energy_audit(sol)["phases"]["steady"]["components"]
    assert audit["relief"]["loss_J"] == pytest.approx(p * q * 1.0, rel=0.01)
    assert audit["pump"]["loss_J"] == pytest.approx(d * n * p / 0.9 - p * q, rel=0.01)
    model = sol.model
    metric = evaluate(sol, read_metrics(model))["relief_loss"]
    assert metric == pytest.approx(audit["relief"]["loss_J"] / 1e3, rel=1e-9)   # kJ, the same integral


@pytest.mark.parametrize("name", sorted(p.stem for p in CIRCUITS.glob("*.yaml")))
def test_the_energy_balance_closes_on_every_bundled_circuit(name):
    model, values = load_model(CIRCUITS / f"{name}.yaml", {})
    t_end = None if "t_end" in (model.spec.sections.get("metrics") or {}) else 1.0
    audit = energy_audit(simulate(model, t_end, values))
    assert audit["balance"] < 1e-6
    for row in audit["phases"].values():
        assert abs(row["balance_J"]) <= 1e-6 * max(abs(row["supplied_J"]), 1e-9) + 1e-9


def test_the_loader_crane_reports_its_phases_and_its_pump_supplies_what_goes(tmp_path):
    audit = energy_audit(_run(CIRCUITS / "loader_crane.yaml"))
    assert set(audit["phases"]) == {"cycle", "lift_and_slew", "all_four", "slew_back"}
    cycle = audit["phases"]["cycle"]
    shares = sum(c["share"] for c in cycle["components"].values() if c["role"] != "boundary")
    assert shares + cycle["stored_J"] / cycle["supplied_J"] == pytest.approx(1.0, abs=1e-6)
    assert cycle["components"]["pump"]["drive_J"] == pytest.approx(cycle["supplied_J"], rel=1e-9)


@pytest.mark.parametrize("body, words", [
    ("relief_loss: {kind: energy_loss, component: releif}", "did you mean 'relief'"),
    ("relief_loss: {kind: energy_loss, component: relief, signal: p}", "names its component"),
    ("relief_loss: {kind: mean, signal: out.p, component: relief}", "what an energy_loss metric is of"),
])
def test_a_wrong_energy_loss_metric_is_refused(tmp_path, body, words):
    path = tmp_path / "r.yaml"
    path.write_text(RELIEF.replace("relief_loss: {kind: energy_loss, component: relief, window: [1 s, 2 s], "
                                   "doc: what the relief burns}", body))
    from hydrolib.errors import HydroError
    with pytest.raises(HydroError, match=words):   # refused when the circuit is read, as every section
        load_model(path, {})


@pytest.mark.parametrize("body, words", [("{cycle: [0 s, 1 s]}", "not 'cycle'"), ("{a: [2 s, 1 s]}", "runs forward"),
                                         ("{a: 1 s}", "expected a window"), ("[a]", "phases is a mapping")])
def test_a_wrong_phase_is_refused_at_its_line(tmp_path, body, words):
    path = tmp_path / "r.yaml"
    path.write_text(RELIEF.replace("phases:\n  steady: [1 s, 2 s]\n", f"phases: {body}\n"))
    with pytest.raises(CircuitErrors, match=words):
        load_model(path, {})
