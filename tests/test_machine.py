"""The whole machine (issue 26): circuits/loader_crane.yaml, four functions on one load-sensing
pump through a flow-sharing valve block, checked against what flow sharing promises, with the
expected numbers worked out here from the file's own values (ξ(u) = (u − overlap)/(1 − overlap),
Q_rated per section, the pump's η_v·D·n), not from hydrolib's kernels."""
import math

import numpy as np
import pytest
import yaml

from hydrolib.api import load_model
from hydrolib.solve.simulate import simulate

from .conftest import CIRCUITS

PATH = CIRCUITS / "loader_crane.yaml"
SECTIONS = ("slew", "lift", "jib", "tele")
RATED = {"slew": 30.0, "lift": 40.0, "jib": 30.0, "tele": 25.0}   # l/min at the 20 bar margin (the file)
OVERLAP = 0.05                                                   # valve_4_3's default, not overridden


@pytest.fixture(scope="module")
def run():
    model, values = load_model(PATH, {})
    return model, simulate(model, None, values)


def _mean(sol, name, a, b, k=1.0):
    w = (sol.t >= a) & (sol.t <= b)
    return float(np.mean(sol[name][w])) * k


def _xi(u):
    return max(0.0, (u - OVERLAP) / (1.0 - OVERLAP))


LPM = 60000.0   # m³/s -> l/min


def test_the_file_says_what_this_test_assumes():
    raw = yaml.safe_load(PATH.read_text())
    comps = raw["components"]
    for s in SECTIONS:
        v = comps[f"{s}_valve"]
        assert v["compensator"] == "flow_sharing" and float(v["rated_flow"].split()[0]) == RATED[s]
        assert "overlap" not in v
    assert raw["parameters"]["margin"]["value"] == "20 bar"


def test_while_the_pump_has_margin_each_function_gets_its_command(run):
    """2-3 s: lift at u = 0.6 and slew at 0.5, 37 l/min of a 64 l/min pump: each section's flow is
    ξ(u)·Q_rated whatever its load (lift 71 bar, slew 30 bar), within the LS line's sensing error
    (it sits about 1 bar under the highest load: 3 % on that section); the others pass nothing."""
    _, sol = run
    for s, u in (("lift", 0.6), ("slew", 0.5)):
        q = _mean(sol, f"{s}_valve.flow_pa", 2.0, 3.0, LPM)
        assert q == pytest.approx(_xi(u) * RATED[s], rel=0.05), s
    for s in ("jib", "tele"):
        assert abs(_mean(sol, f"{s}_valve.flow_pa", 2.0, 3.0, LPM)) < 0.05
    # the pump holds its margin above the LS line: not saturated
    dp = _mean(sol, "pump_out.p", 2.0, 3.0) - _mean(sol, "load_sense.p", 2.0, 3.0)
    assert dp == pytest.approx(20e5, abs=1e5)
    assert _mean(sol, "pump.fraction", 2.0, 3.0) < 0.8


def test_when_the_pump_saturates_the_flows_share_in_the_proportion_of_the_openings(run):
    """4.5-6 s: all four at u = 1 ask 125 l/min of a pump that gives η_v·D·n = 64 l/min: it runs at
    full displacement, its margin collapses, and every section gets Q_rated/ΣQ_rated of what it
    delivers (none stops: the lift, the highest load, keeps its share)."""
    _, sol = run
    assert _mean(sol, "pump.fraction", 4.5, 6.0) == pytest.approx(1.0, abs=1e-3)
    q = {s: _mean(sol, f"{s}_valve.flow_pa", 4.5, 6.0, LPM) for s in SECTIONS}
    total = sum(q.values())
    q_pump_max = 0.95 * 45e-6 * 1500 / 60 * LPM          # η_v D n: 64.1 l/min
    leak = 0.01 * _mean(sol, "pump_out.p", 4.5, 6.0) / 1e5  # the pump's own 0.01 l/min/bar
    assert total == pytest.approx(q_pump_max - leak, rel=0.02)
    for s in SECTIONS:
        assert q[s] / total == pytest.approx(RATED[s] / sum(RATED.values()), rel=0.04), s
    margin = _mean(sol, "pump_out.p", 4.5, 6.0) - _mean(sol, "load_sense.p", 4.5, 6.0)
    assert margin < 10e5                                  # what the pump cannot keep
    # the cylinders move at their share: v = Q / A_piston
    a_lift = math.pi / 4 * 0.125 ** 2
    assert _mean(sol, "lift_mech.v", 4.5, 6.0) == pytest.approx(q["lift"] / LPM / a_lift, rel=0.02)


def test_pressures_stay_within_the_reliefs(run):
    """The main relief (250 bar, 3 bar override) over the pump; the cross-port reliefs (160 bar,
    their 10 bar override and the flow they pass) over the slew motor, which they brake at 6.3 s."""
    _, sol = run
    assert float(np.max(sol["pump_out.p"])) < 253e5
    for net in ("slew_a", "slew_b"):
        assert float(np.max(sol[f"{net}.p"])) < 175e5
    assert float(np.max(sol["slew_b.p"])) > 150e5          # it did brake on its relief
    assert float(np.min(sol["slew_a.p"])) > -1e5           # the anti-cavitation checks refill


def test_the_pump_and_margin_optimisation_converges_to_one_answer_whatever_the_seed():
    """hydro optimize on the machine: a broken constraint costs the penalty plus how far it is
    broken (`infeasible: graded`), so the Complex reads a direction off the cliff at v_lift = 40 mm/s,
    and the objective weighs a tenth of the pump's size. Seeds 1, 2 and 3 converge within the
    default 100 designs to the same design: e within 1e-3 (the declared tolerance), the margin
    within 0.1 bar, the displacement within 5 % (the energy barely moves with it)."""
    from hydrolib.analyses.metrics import read_metrics
    from hydrolib.analyses.optimize.evaluate import Evaluator
    from hydrolib.analyses.optimize.problem import read_optimize_spec, works
    from hydrolib.analyses.optimize.study import nominal_metrics, optimize
    model, _ = load_model(PATH, {})
    ospec = read_optimize_spec(model.spec, read_metrics(model))
    assert ospec.infeasible == "graded" and ospec.max_evaluations == 100
    ev = Evaluator(model, dict(ospec.initial), tuple(v.name for v in ospec.variables), ospec.load, None)
    nominal = nominal_metrics(ev, ospec)
    runs = [optimize(ev, "design", ospec, None, nominal, seed=seed) for seed in (1, 2, 3)]
    for r in runs:
        assert r.converged and r.evaluations <= 100 and r.works
        assert works("design", r.ms, ospec) and r.ms[0]["v_lift_shared"] >= 0.04
    e = [r.e for r in runs]
    assert max(e) - min(e) < 1e-3
    margins = [r.design["margin"] for r in runs]
    assert max(margins) - min(margins) < 0.1e5
    d = [r.design["displacement"] for r in runs]
    assert max(d) / min(d) < 1.05
