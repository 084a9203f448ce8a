"""The load-sense law of flow-sharing (LUDV) and load-sensing sections, against the principle
worked out here by hand, with our own orifice law and our own solver (scipy's fsolve), from the
circuit files' values, never from hydrolib's kernels.

The LUDV principle: the pump holds p_P = p_LS + Δp_margin; each section's compensator sits after
its metering edge and holds the edge's outlet at the highest load, so every edge sees
p_P − max(p_load, p_LS); the LS line is fed from the highest section through its sense passage
(Cv_s, whatever the opening) and drained by the bleed: Cv_s·√(p_hi − p_LS) = Cv_bleed·√p_LS; that
sense flow passes the highest section's edge, so its work port gets the edge's flow less it.
"""
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.optimize import fsolve

from hydrolib.api import load_model
from hydrolib.errors import HydroError
from hydrolib.solve.simulate import simulate

from .conftest import CIRCUITS

HERE = Path(__file__).parent / "circuits"
G = 9.80665
BAR = 1e5
DP_T = 0.2e5                       # the circuits' laminar_pressure_drop
CV_S = 3e-8                        # valve_4_3's documented sense_flow_coefficient (0.5 l/min at 1 bar)
OVERLAP = 0.05                     # valve_4_3's default overlap
LPM = 60000.0


def root(dp):
    """The orifice law's √Δp with its laminar region below Δp_t (the circuits' fluid)."""
    return dp / math.sqrt(math.sqrt(dp * dp + DP_T * DP_T))


def cv(q_lpm, dp_bar):
    return q_lpm / LPM / math.sqrt(dp_bar * BAR)


def xi(u):
    return max(0.0, (u - OVERLAP) / (1.0 - OVERLAP))


def area(d):
    return math.pi / 4 * d * d


def ludv(functions, margin, cv_bleed):
    """Steady lifting at constant speed: per function (m, D_p, D_r, Cv, ξ) the speed, both chamber
    pressures, and the LS and pump pressures, by the LUDV principle (no friction, no leakage)."""
    n = len(functions)

    def residual(x):
        p_ls = x[0] * BAR
        p_p = p_ls + margin
        out = []
        loads = [x[1 + 3 * i + 1] * BAR for i in range(n)]
        hi = int(np.argmax(loads))
        q_s = CV_S * root(max(loads[hi] - p_ls, 0.0))
        out.append((q_s - cv_bleed * root(p_ls)) * 1e6)
        for i, (m, dp_, dr, c, x_i) in enumerate(functions):
            v, pa, pb = x[1 + 3 * i] * 1e-3, x[2 + 3 * i] * BAR, x[3 + 3 * i] * BAR
            ap, ar = area(dp_), area(dp_) - area(dr)
            q_edge = c * x_i * root(max(p_p - max(pa, p_ls), 0.0))
            out += [(pa * ap - pb * ar - m * G) / 1e3,
                    (v * ap - (q_edge - (q_s if i == hi else 0.0))) * 1e6,
                    (v * ar - c * x_i * root(pb)) * 1e6]
        return out

    guess = [100.0] + [v for f in functions for v in (50.0, f[0] * G / area(f[1]) / BAR, 5.0)]
    x, _, ok, msg = fsolve(residual, guess, full_output=True, xtol=1e-12)
    assert ok == 1, msg
    return {"p_ls": x[0] * BAR, "p_pump": x[0] * BAR + margin,
            "v": [x[1 + 3 * i] * 1e-3 for i in range(n)], "p_a": [x[2 + 3 * i] * BAR for i in range(n)]}


def _mean(sol, name, a, b):
    w = (sol.t >= a) & (sol.t <= b)
    return float(np.mean(sol[name][w]))


@pytest.fixture(scope="module")
def two():
    model, values = load_model(HERE / "ls_two_functions.yaml", {})
    return simulate(model, None, values)


@pytest.mark.parametrize("u, window", [(0.4, (2.5, 3.0)), (1.0, (4.6, 5.0))])
def test_two_functions_follow_the_ludv_principle_within_one_percent(two, u, window):
    """u = 0.4 (ξ = 0.37) and u = 1: with the sense passage opening with the spool, as before,
    the LS line sat 1/ξ² = 7.4 times its documented 1 bar under the load at u = 0.4, and the
    heavy lift ran 5 % slow; now both agree with the principle whatever the opening."""
    c = cv(40.0, 20.0)
    functions = [(10000.0, 0.100, 0.056, c, xi(u)), (2000.0, 0.080, 0.045, c, xi(u))]
    hand = ludv(functions, 20 * BAR, cv(0.5, 200.0))
    sol = two
    a, b = window
    assert _mean(sol, "load_sense.p", a, b) == pytest.approx(hand["p_ls"], rel=0.01)
    assert _mean(sol, "gallery.p", a, b) == pytest.approx(hand["p_pump"], rel=0.01)
    for i, name in enumerate(("heavy", "light")):
        assert _mean(sol, f"{name}_mech.v", a, b) == pytest.approx(hand["v"][i], rel=0.01), name
        assert _mean(sol, f"{name}_piston.p", a, b) == pytest.approx(hand["p_a"][i], rel=0.01), name
    # the LS line sits the documented drop under the highest load: (Q_bleed/Cv_s)², half a bar at 125 bar
    drop = _mean(sol, "heavy_piston.p", a, b) - _mean(sol, "load_sense.p", a, b)
    assert drop == pytest.approx(hand["p_a"][0] - hand["p_ls"], rel=0.05)
    assert 0.3 * BAR < drop < 0.8 * BAR


def test_the_sense_flow_passes_the_edge_and_the_volume_balances(two):
    """The pump delivers what the edges pass: no sense flow drawn beside them (at steady lifting,
    the pump's flow is the two pistons' A·v plus the bleed, which the highest section's sense
    passage feeds from its edge)."""
    sol = two
    a, b = 2.5, 3.0
    q_pump = _mean(sol, "pump.flow", a, b)
    q_pistons = (area(0.100) * _mean(sol, "heavy_mech.v", a, b) + area(0.080) * _mean(sol, "light_mech.v", a, b))
    q_bleed = _mean(sol, "ls_bleed.flow", a, b)
    assert q_pump == pytest.approx(q_pistons + q_bleed, rel=2e-3)
    q_edge = _mean(sol, "heavy_valve.flow_pa", a, b)
    assert q_edge - area(0.100) * _mean(sol, "heavy_mech.v", a, b) == pytest.approx(q_bleed, rel=0.02)


def _loader_crane(tmp_path, u):
    """The bundled loader crane with the lift alone at command u (the other sections centred)."""
    raw = yaml.safe_load((CIRCUITS / "loader_crane.yaml").read_text())
    comps = raw["components"]
    comps["u_lift"]["points"] = [["0 s", 0], ["0.5 s", 0], ["0.8 s", u], ["3 s", u], ["3.3 s", 0]]
    for s in ("slew", "jib", "tele"):
        comps[f"u_{s}"]["points"] = [["0 s", 0], ["1 s", 0]]
    raw["metrics"] = {"t_end": "3 s"}
    for section in ("optimize", "robustness", "phases"):   # they name the metrics and times left out
        raw.pop(section, None)
    path = tmp_path / f"lift_{u}.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


@pytest.mark.parametrize("u", [0.4, 1.0])
def test_the_loader_crane_lift_follows_the_ludv_principle(tmp_path, u):
    """The bundled machine's lift section alone at u = 0.4 and 1 (its 8 t on a 125 mm bore,
    800 N of static friction): LS and pump pressure, lift speed by hand within 1 %. The 5 m hose
    between pump and block is at steady flow a few tenths of a bar: it is read from the run (the
    gallery's pressure is the block's p_P, the pump's outlet is a margin over the LS line)."""
    model, values = load_model(_loader_crane(tmp_path, u), {})
    sol = simulate(model, None, values)
    a, b = 2.0, 2.9
    c = cv(40.0, 20.0)
    m_eq = 8000.0 + 800.0 / G                      # the static friction, lifting, as a weight
    hand = ludv([(m_eq, 0.125, 0.070, c, xi(u))], 20 * BAR, cv(0.5, 200.0))
    hose_drop = _mean(sol, "pump_out.p", a, b) - _mean(sol, "gallery.p", a, b)
    assert 0.0 <= hose_drop < 1.5 * BAR
    assert _mean(sol, "load_sense.p", a, b) == pytest.approx(hand["p_ls"], rel=0.01)
    assert _mean(sol, "pump_out.p", a, b) == pytest.approx(hand["p_pump"], rel=0.01)
    # the edge sees the margin less the hose's drop and the sense drop: speed by hand at that Δp
    p_block = _mean(sol, "gallery.p", a, b)
    p_a = _mean(sol, "lift_piston.p", a, b)
    q_s = CV_S * root(p_a - _mean(sol, "load_sense.p", a, b))
    v_hand = (c * xi(u) * root(p_block - p_a) - q_s) / area(0.125)
    assert _mean(sol, "lift_mech.v", a, b) == pytest.approx(v_hand, rel=0.01)
    assert _mean(sol, "lift_mech.v", a, b) == pytest.approx(hand["v"][0], rel=0.02)


LS_LIFT_UNCOMPENSATED = """
name: ls_sensing_section
description: an uncompensated load-sensing section senses the port its spool feeds
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  tank: {type: tank}
  pump: {type: variable_pump, control: load_sensing, displacement: 16 cm^3/rev, speed: 1500 rpm,
         margin_pressure: 20 bar, control_band: 20 bar, leakage_coefficient: 0.01 l/min/bar, initial_fraction: 0}
  relief: {type: pilot_relief_valve, crack_pressure: 250 bar, nominal_flow: 60 l/min, nominal_pressure_drop: 260 bar}
  pump_line: {type: volume, volume: 1 l}
  valve: {type: valve_4_3, centre: closed, rated_flow: 30 l/min, rated_pressure_drop: 20 bar, overlap: 0.05}
  ls_line: {type: volume, volume: 0.05 l}
  ls_bleed: {type: orifice, nominal_flow: 0.5 l/min, nominal_pressure_drop: 200 bar}
  cylinder: {type: cylinder, piston_diameter: 63 mm, rod_diameter: 36 mm, stroke: 500 mm,
             piston_dead_volume: 0.2 l, rod_dead_volume: 0.2 l}
  load: {type: mass, mass: 1000 kg, initial_position: 0.3 m}
  command: {type: profile, points: [[0 s, 0], [0.5 s, 0], [0.7 s, -0.6], [2.5 s, -0.6], [2.7 s, 0]]}
connections:
  suction: [tank.t, pump.inlet, relief.T, valve.T, ls_bleed.b]
  supply_line: [pump.outlet, relief.P, pump_line.a, valve.P]
  piston_side: [valve.A, cylinder.piston]
  rod_side: [valve.B, cylinder.rod]
  load_sense: [valve.LS, ls_line.a, ls_bleed.a, pump.load_sense]
  rod: [cylinder.mech, load.mech]
  u: [command.out, valve.command]
initial:
  piston_side: hold
  supply_line: 20 bar
  load_sense: 0 bar
metrics:
  t_end: 2.5 s
"""


def test_an_uncompensated_section_senses_the_port_its_spool_feeds(tmp_path):
    """Lowering 1 t (u < 0 feeds B, A meters out): the section senses the rod side it feeds, not
    the piston side, which the metering-out edge holds higher and which a shuttle across A and B
    would pick, so the pump stands a margin above the rod side's pressure."""
    path = tmp_path / "sensing.yaml"
    path.write_text(LS_LIFT_UNCOMPENSATED)
    model, values = load_model(path, {})
    sol = simulate(model, None, values)
    a, b = 1.5, 2.4
    p_rod, p_piston = _mean(sol, "rod_side.p", a, b), _mean(sol, "piston_side.p", a, b)
    assert p_piston > p_rod + 10 * BAR              # the load, metered out through A→T
    assert _mean(sol, "rod.v", a, b) < -0.01  # lowering
    p_ls = _mean(sol, "load_sense.p", a, b)
    assert p_ls < p_rod + 0.01 * BAR
    # the sense passage passes what the bleed drains (both laminar at this 0.1 bar drop)
    assert CV_S * root(p_rod - p_ls) == pytest.approx(cv(0.5, 200.0) * root(p_ls), rel=0.02)
    assert _mean(sol, "supply_line.p", a, b) == pytest.approx(p_ls + 20 * BAR, abs=0.5 * BAR)


def test_an_ls_port_on_an_inlet_compensated_section_is_refused(tmp_path):
    text = LS_LIFT_UNCOMPENSATED.replace("valve: {type: valve_4_3, centre: closed",
                                         "valve: {type: valve_4_3, compensator: inlet, centre: closed")
    path = tmp_path / "inlet.yaml"
    path.write_text(text)
    with pytest.raises(HydroError, match="compensator 'inlet' senses its own work port") as exc:
        load_model(path, {})
    assert "load_sense" in str(exc.value.where) or "load_sense" in str(exc.value)


def test_with_spool_is_a_choice_that_opens_the_sense_passage_with_the_edge(tmp_path):
    """sense_passage: with_spool (Cv_s·ξ): the LS line then sits 1/ξ² times the documented drop
    under the highest load (7.4 times at u = 0.4), as such a valve family does."""
    raw = yaml.safe_load((HERE / "ls_two_functions.yaml").read_text())
    for v in ("heavy_valve", "light_valve"):
        raw["components"][v]["sense_passage"] = "with_spool"
    path = tmp_path / "with_spool.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    model, values = load_model(path, {})
    sol = simulate(model, None, values)
    drop = _mean(sol, "heavy_piston.p", 2.5, 3.0) - _mean(sol, "load_sense.p", 2.5, 3.0)
    x = xi(0.4)
    # Cv_s·ξ·√drop = Cv_bleed·√p_LS
    p_ls = _mean(sol, "load_sense.p", 2.5, 3.0)
    assert drop == pytest.approx((cv(0.5, 200.0) * root(p_ls) / (CV_S * x)) ** 2, rel=0.03)
    assert drop > 3 * BAR                               # 7.4 times the fixed passage's half bar
