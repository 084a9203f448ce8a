"""Every catalogue effect in the limit where it must vanish or conserve (issue 12, point 1).

The answers are physical statements, not replays: a closed valve with spool friction stays shut,
a load held by it does not drift, an overlap is a delay that full stroke still overcomes, a leak
needs a pressure difference, air dissolves into stiffness at high pressure, a line without flow
has no pressure drop.
"""
import numpy as np
import pytest

from hydrolib.read.circuit import loads_circuit
from hydrolib.compile.compiler import compile_circuit
from hydrolib.components.valve43 import delayed_edge, overlap_table
from hydrolib.components.fluid import effective_bulk_modulus
from hydrolib.components.valves import cbv_flow
from hydrolib.solve.simulate import simulate

from .conftest import CIRCUITS

K_S, P_CR, PSI, BAND = 300e5, 235e5, 3.0, 20e5


def _settle(balance_pressure, mem, steps=4000, dt=1e-4):
    """The CBV memory under a constant pressure balance, by explicit Euler written here."""
    p_load = balance_pressure + P_CR          # pilot at 0: balance = (p_load - p_cr) / k_s
    for _ in range(steps):
        _, xi, d = cbv_flow(p_load, 0.0, 0.0, PSI, P_CR, K_S, 1e-6, 2e4, 0.0, 0.0, 1.0, BAND, 0.005, mem)
        mem += dt * d
    return xi, mem


@pytest.mark.parametrize("start", [0.0, 0.05, 0.5, 1.0])
def test_hysteresis_shuts_a_valve_whose_balance_is_below_the_band(start):
    xi, _ = _settle(-0.2 * K_S, start)           # balance -0.2, band/2 = 1/30 in opening
    assert xi < 1e-15                            # the freed spool's lag decays to the seat


@pytest.mark.parametrize("start", [0.0, 0.5, 0.95])
def test_hysteresis_opens_fully_above_the_band(start):
    xi, _ = _settle(1.2 * K_S, start)
    assert xi == pytest.approx(1.0, abs=1e-12)


def test_hysteresis_holds_inside_the_band_and_plays_outside():
    xi, mem = _settle(0.5 * K_S, 0.5)             # inside ±band/2: held where it was
    assert xi == pytest.approx(0.5, abs=1e-9)
    xi, _ = _settle(0.7 * K_S, mem)              # pushed beyond: trails the balance by band/2
    assert xi == pytest.approx(0.7 - 0.5 * BAND / K_S, abs=1e-6)


BENCH = """
name: hold_bench
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  pump: {type: flow_source}
  hose: {type: volume, volume: 1 l}
  cbv:
    type: counterbalance_valve
    pilot_ratio: 5
    crack_pressure: 180 bar
    spring_stiffness: 295 bar
    flow_coefficient: 1.58e-6 m^3/s/Pa^0.5
    check_flow_coefficient: 1.58e-6 m^3/s/Pa^0.5
    effects: {hysteresis: {band: BAND bar}}
  pilot: {type: pressure_source, pressure: 25 bar}
  outlet: {type: pressure_source, pressure: 1 bar}
  flow_ramp:
    type: profile
    points: [[0 s, 0 l/min], [1 s, 0 l/min], [6 s, 60 l/min], [8 s, 60 l/min], [13 s, 0 l/min]]
connections:
  load: [pump.out, hose.a, cbv.load]
  valve_port: [cbv.valve, outlet.out]
  pilot_port: [cbv.pilot, pilot.out]
  Q: [flow_ramp.out, pump.value]
outputs:
  p2: {signal: load.p, unit: bar}
metrics: {t_end: 20 s}
"""


@pytest.mark.parametrize("band", [0, 10, 40])
def test_cbv_bench_holds_its_hose_pressure_once_closed(band):
    """Ramp up, hold, ramp down to zero flow: the valve closes and the hose keeps its pressure
    (it cannot fall to the outlet, as it did when the band was played on the clipped opening).
    It closes where the balance is band/2 below cracking: p2 = p_cr - ψ·p_pilot - band/2."""
    text = BENCH.replace("BAND", str(band))
    if band == 0:
        text = text.replace("effects: {hysteresis: {band: 0 bar}}", "")
    sol = simulate(compile_circuit(loads_circuit(text)))
    p2 = sol["p2"] / 1e5
    late = sol.t > 15.0
    closing = 180 - 5 * 25 - band / 2
    assert p2[late].min() > closing - 1.5
    assert np.ptp(p2[late]) < 0.05                # held: no leak once shut
    assert sol["cbv.opening"][late].max() < 1e-9


HOLD = """
name: load_hold
fluid: {bulk_modulus: 1.0e9 Pa}
components:
  tank: {type: tank}
  tank2: {type: tank}
  cbv:
    type: counterbalance_valve
    pilot_ratio: 3
    crack_pressure: 235 bar
    spring_stiffness: 300 bar
    flow_coefficient: 1.58e-6 m^3/s/Pa^0.5
    check_flow_coefficient: 1.58e-6 m^3/s/Pa^0.5
    effects: {hysteresis: {band: 30 bar}}
  cylinder:
    type: cylinder
    piston_diameter: 125 mm
    rod_diameter: 80 mm
    stroke: 1 m
    piston_dead_volume: 0.5 l
    rod_dead_volume: 0.5 l
  load: {type: mass, mass: 15000 kg, initial_position: 0.5 m}
  pilot: {type: pressure_source}
  pulse:                      # a pilot pulse opens the valve and lets the load down a little
    type: profile
    points: [[0 s, 0 bar], [1 s, 0 bar], [1.2 s, 60 bar], [1.4 s, 60 bar], [1.6 s, 0 bar]]
connections:
  piston_side: [cbv.load, cylinder.piston]
  rod_side: [tank.t, cylinder.rod]
  pilot_port: [cbv.pilot, pilot.out]
  pilot_signal: [pulse.out, pilot.value]
  valve_port: [cbv.valve, tank2.t]
  rod: [cylinder.mech, load.mech]
initial: {piston_side: hold}
outputs:
  s: {signal: rod.s, unit: m}
  p2: {signal: piston_side.p, unit: bar}
metrics: {t_end: 5 s}
"""


def test_a_load_held_by_a_cbv_with_hysteresis_does_not_drift():
    """Once the pilot pulse is over, the valve shuts and the load stays where it stopped."""
    sol = simulate(compile_circuit(loads_circuit(HOLD)))
    a_p = np.pi / 4 * 0.125 ** 2
    assert sol["p2"][0] == pytest.approx(15000 * 9.81 / a_p, rel=0.05)    # below cracking: shut
    s = sol["s"]
    assert s[sol.t > 2.0][0] < 0.5 - 1e-3                                 # the pulse lowered it
    # then it is held: it rings on the oil column, but its mean stays put (the old leak: 56 mm)
    early, late = s[(sol.t > 2.5) & (sol.t < 3.5)].mean(), s[sol.t > 4.0].mean()
    assert abs(late - early) < 1e-4


def test_deadband_delays_every_edge_and_vanishes_at_full_stroke():
    n = 2
    for edge, positive in (("PA", 1.0), ("BT", 1.0), ("PB", 0.0), ("AT", 0.0)):   # ISO
        xs, ys = overlap_table(edge, 0.1)
        v = np.array(xs + ys)
        full = 1.0 if positive else -1.0
        assert delayed_edge(full, v, 0, n, positive, 0.2) == pytest.approx(1.0)   # full stroke: fully open
        assert delayed_edge(full * 0.3, v, 0, n, positive, 0.2) == 0.0            # within the new overlap
        assert delayed_edge(full * 0.5, v, 0, n, positive, 0.0) == pytest.approx(4 / 9)  # extra 0: the table


def test_extra_overlap_equals_a_wider_declared_overlap():
    """10 % declared + 4 % extra is exactly the 14 % spool (the independent model of issue 12)."""
    v10 = np.array(sum(overlap_table("PA", 0.10), []))
    v14 = np.array(sum(overlap_table("PA", 0.14), []))
    for y in np.linspace(-1, 1, 41):
        assert delayed_edge(y, v10, 0, 2, 1.0, 0.04) == pytest.approx(delayed_edge(y, v14, 0, 2, 1.0, 0.0), abs=1e-12)


def test_deadband_closes_an_underlapped_return_edge_at_neutral():
    xs, ys = [-0.02, 0.10, 1.0], [0.0, 0.03, 1.0]     # the crane's B→T edge (ISO): open at y = 0
    v = np.array(xs + ys)
    assert delayed_edge(0.0, v, 0, 3, 1.0, 0.0) > 0
    assert delayed_edge(0.0, v, 0, 3, 1.0, 0.04) == 0.0
    assert delayed_edge(1.0, v, 0, 3, 1.0, 0.04) == pytest.approx(1.0)


def test_entrained_air_vanishes_at_high_pressure_and_zero_fraction():
    beta = 1e9
    assert effective_bulk_modulus(50e5, beta, 1.0, 0.0, 1.4, 0.0, -0.97e5, 0.2e5, 0.0, 0.01) == pytest.approx(beta)
    low, mid, high = (effective_bulk_modulus(p, beta, 1.0, 0.015, 1.4, 0.0, -0.97e5, 0.2e5, 0.0, 0.01) for p in (5e5, 200e5, 2000e5))
    assert low < 0.2 * beta < mid            # air dominates near atmospheric pressure
    assert mid == pytest.approx(beta, rel=0.03) and high == pytest.approx(beta, rel=2e-3)


LEAK = """
name: leak_check
fluid: {bulk_modulus: 1.0e9 Pa}
components:
  src: {type: pressure_source, pressure: 100 bar}
  line: {type: line, volume: 0.1 l, effects: {resistance: {coefficient: 1e10 Pa*s/m^3}}}
  port: {type: orifice, flow_coefficient: 1e-7 m^3/s/Pa^0.5}
  cylinder:
    type: cylinder
    piston_diameter: 63 mm
    rod_diameter: 36 mm
    stroke: 1 m
    piston_dead_volume: 0.2 l
    rod_dead_volume: 0.2 l
    effects: {leakage: {coefficient: 1e-11 m^3/s/Pa}}
  clamp: {type: motion_source, position: 0.5 m}
connections:
  feed: [src.out, line.a]
  line_end: [line.b, port.a]
  piston_side: [port.b, cylinder.piston]
  rod_side: [cylinder.rod]
  rod: [cylinder.mech, clamp.mech]
outputs:
  pa: {signal: piston_side.p, unit: bar}
  pb: {signal: rod_side.p, unit: bar}
metrics: {t_end: 20 s}
"""


def test_leakage_and_line_resistance_vanish_without_a_pressure_difference():
    """A clamped piston leaking into a closed rod side, fed through a resistive line: the leak
    carries flow only while the chambers differ (time constant V/C_l ~ 30 ms + the line's RC),
    and then the line carries no flow and drops no pressure."""
    sol = simulate(compile_circuit(loads_circuit(LEAK)))
    assert sol["pb"][10] < 90e5                                   # early: the chambers differ
    assert sol["pa"][-1] == pytest.approx(100e5, abs=1.0)        # late: no drop along the line
    assert sol["pb"][-1] == pytest.approx(100e5, abs=1.0)        # no difference across the piston
    assert abs(sol["line.flow"][-1]) < 1e-12


def test_cavitation_releases_dissolved_air_below_saturation_and_none_above():
    """Above the saturation pressure the cavitation effect changes nothing; between it and the vapour
    pressure a growing free-air fraction softens the oil (the air law of the entrained_air effect
    with x0 = α (p_sat - p)/(p_sat - p_vap)), and at the vapour pressure the oil gives way."""
    from hydrolib.components.fluid import effective_bulk_modulus
    beta = 1.0e9
    assert effective_bulk_modulus(5e5, beta, 0.0, 0.0, 1.4, 1.0, -0.97e5, 0.2e5, 0.0, 0.01) == beta
    p = -0.5e5                                     # halfway: x0 = 0.01 · 0.5 / 0.97
    x0 = 0.01 * 0.5e5 / 0.97e5
    p_abs = p + 1e5
    va = x0 * (1e5 / p_abs) ** (1 / 1.4)
    x = va / (1 - x0 + va)
    expect = 1 / ((1 - x) / beta + x / (1.4 * p_abs)) * min(1.0, (p + 0.97e5) / 0.2e5)
    assert effective_bulk_modulus(p, beta, 0.0, 0.0, 1.4, 1.0, -0.97e5, 0.2e5, 0.0, 0.01) == pytest.approx(expect)
    assert expect < 0.05 * beta                    # an air-softened oil at 0.5 bar absolute
    assert effective_bulk_modulus(-0.97e5, beta, 0.0, 0.0, 1.4, 1.0, -0.97e5, 0.2e5, 0.0, 0.01) < 1e-5 * beta


def test_friction_terms_vanish_at_rest_and_the_symmetric_shapes_turn_with_the_motion():
    """The dictionary's sum is friction: nothing at standstill whatever the coefficients; the
    symmetric shapes flip with v, the two direction shapes do not; each reads its own coefficient."""
    import numpy as np

    from hydrolib.components.cylinder import FRICTION_TERMS, friction_terms as terms
    from hydrolib.smooth_laws import sat

    def friction_terms(v, v0, p_a, p_b, c, k):   # as the cylinder emits it: the direction of eq. 8
        return terms(v, sat(v, v0), p_a, p_b, c, k)
    rng = np.random.default_rng(3)
    th = np.concatenate([[7.0, 7.0], rng.normal(0, 100, len(FRICTION_TERMS))])   # read from offset 2
    for p in (0.0, 50e5, 200e5):
        assert friction_terms(0.0, 0.005, p, p, th, 2) == 0.0
    sym, direction = th.copy(), th.copy()
    sym[2 + 8:] = 0.0                 # all but the two direction shapes
    direction[2:2 + 8] = 0.0
    for v in (1e-4, 3e-3, 0.05, 0.3):
        assert friction_terms(-v, 0.005, 80e5, 10e5, sym, 2) == pytest.approx(-friction_terms(v, 0.005, 80e5, 10e5, sym, 2))
        assert friction_terms(-v, 0.005, 80e5, 10e5, direction, 2) == pytest.approx(friction_terms(v, 0.005, 80e5, 10e5, direction, 2))
    one = np.zeros(len(FRICTION_TERMS))
    one[2] = 1000.0                   # quadratic alone: 1 kN at 0.1 m/s
    assert friction_terms(0.1, 0.005, 0.0, 0.0, one, 0) == pytest.approx(1000.0)


def test_friction_terms_are_each_shape_as_described_to_the_bit_with_most_coefficients_zero():
    """The sum as FRICTION_TERMS describes it, written here shape by shape, for coefficient sets
    with most shapes at 0 (as a fitted sum of two or three has them; the kernel skips those): close
    to the described sum, and equal to the bit to every shape evaluated and grouped as before."""
    import math

    import numpy as np

    from hydrolib.components.cylinder import FRICTION_TERMS, friction_terms

    def described(v, d, p_a, p_b):
        x, pm = v / 0.1, 0.5 * (p_a + p_b) / 1e7
        return [d, x, d * x * x, d * math.sqrt(abs(x)), d * math.exp(-(v / 0.001) ** 2),
                d * math.exp(-(v / 0.01) ** 2), d * math.exp(-abs(v) / 0.003), d * pm, abs(d), abs(d) * pm]
    rng = np.random.default_rng(11)
    for _ in range(300):
        c = rng.normal(0, 100, len(FRICTION_TERMS)) * (rng.random(len(FRICTION_TERMS)) < 0.3)
        v = rng.choice([-1, 1]) * 10 ** rng.uniform(-5, -0.5)
        d, p_a, p_b = math.tanh(v / 0.004), rng.uniform(0, 3e7), rng.uniform(0, 3e7)
        got = friction_terms(v, d, p_a, p_b, c, 0)
        assert got == pytest.approx(sum(ci * s for ci, s in zip(c, described(v, d, p_a, p_b))), rel=1e-12, abs=1e-9)
        x, pm, a1, a10 = v / 0.1, 0.5 * (p_a + p_b) / 1e7, v / 0.001, v / 0.01
        assert got == (d * (c[0] + c[2] * x * x + c[3] * math.sqrt(abs(x)) + c[4] * math.exp(-a1 * a1)
                            + c[5] * math.exp(-a10 * a10) + c[6] * math.exp(-abs(v) / 0.003) + c[7] * pm)
                       + c[1] * x + abs(d) * (c[8] + c[9] * pm))
    assert friction_terms(0.02, 1.0, 0.0, 0.0, np.zeros(len(FRICTION_TERMS)), 0) == 0.0


def _rod_force(v, p_a=80e5, p_b=10e5, **on):
    """The rod force at mid stroke, a 63/36 mm cylinder, F_s 500 N, C_p 0.02, as the cylinder emits
    it: cylinder_force less each friction effect's own kernel; effects given by name."""
    from hydrolib.components.cylinder import (cylinder_force, direction_friction, friction_direction, load_friction,
                                              stribeck_friction)
    e = {"visc_on": 0.0, "visc_b": 2e4, "pf_on": 0.0, "pf_c": 0.03, "st_on": 0.0, "st_f": 2e3, "st_v": 0.02,
         "dir_on": 0.0, "dir_d": 1e3, **on}
    a_p, phi, v0 = 0.25 * np.pi * 0.063 ** 2, 1 - (36 / 63) ** 2, 0.005
    d = friction_direction(v, v0, 0.0)     # eq. 8's ramp, the default transition
    f = cylinder_force(p_a, p_b, 0.5, v, a_p, phi, 1.0, 500.0, 0.02, d, 1e9, 1e6)
    return (f - e["visc_on"] * e["visc_b"] * v - load_friction(e["pf_on"], p_a, p_b, a_p, phi, d, e["pf_c"])
            - stribeck_friction(e["st_on"], v, d, e["st_f"], e["st_v"]) - direction_friction(e["dir_on"], d, e["dir_d"]))


FRICTION_EFFECTS = [{"visc_on": 1.0}, {"pf_on": 1.0}, {"st_on": 1.0}, {"dir_on": 1.0}]


@pytest.mark.parametrize("on", FRICTION_EFFECTS, ids=lambda on: next(iter(on)))
def test_every_friction_effect_vanishes_at_rest(on):
    """At standstill the rod force is the hydraulic force alone, with any friction effect on."""
    f_h = (80e5 - (1 - (36 / 63) ** 2) * 10e5) * 0.25 * np.pi * 0.063 ** 2
    assert _rod_force(0.0, **on) == pytest.approx(f_h, rel=1e-12)


def test_friction_effects_limits_in_speed_and_pressure():
    """Stribeck is gone at speed and whole below it; pressure friction is gone without pressure;
    direction friction makes the directions differ by 2Δ (F + Δ extending, F − Δ retracting);
    viscous friction is b·v."""
    from hydrolib.smooth_laws import sat
    f_h = _rod_force(0.0)
    assert _rod_force(0.3, st_on=1.0) == pytest.approx(_rod_force(0.3), abs=1e-6)    # 15 Stribeck speeds
    assert _rod_force(0.02) - _rod_force(0.02, st_on=1.0) == pytest.approx(2e3 * np.exp(-1) * sat(0.02, 0.005))
    assert _rod_force(0.1, p_a=0.0, p_b=0.0, pf_on=1.0) == _rod_force(0.1, p_a=0.0, p_b=0.0)
    extending = f_h - _rod_force(0.1, dir_on=1.0)           # friction magnitudes, each direction
    retracting = _rod_force(-0.1, dir_on=1.0) - f_h
    base = f_h - _rod_force(0.1)
    assert base == pytest.approx(_rod_force(-0.1) - f_h)    # without it the seal is symmetric
    assert extending - retracting == pytest.approx(2 * 1e3, rel=1e-3)
    assert 0.5 * (extending + retracting) == pytest.approx(base, rel=1e-6)
    assert _rod_force(0.1) - _rod_force(0.1, visc_on=1.0) == pytest.approx(2e4 * 0.1, rel=1e-9)


@pytest.mark.parametrize("which", ["leakage_terms", "flow_terms"])
def test_flow_dictionaries_carry_no_flow_without_a_pressure_drop_and_never_up_it(which):
    """Each shape of the cylinder's and the CBV's flow dictionaries is a leak: nothing at Δp = 0,
    odd in Δp, whatever the coefficients, the speed or the opening."""
    from hydrolib.components.cylinder import LEAKAGE_TERMS, leakage_terms
    from hydrolib.components.valves import FLOW_TERMS, cbv_flow_terms
    names = LEAKAGE_TERMS if which == "leakage_terms" else FLOW_TERMS
    rng = np.random.default_rng(5)
    for _ in range(20):
        c = np.concatenate([[9.0], rng.normal(0, 1e-4, len(names))])   # read from offset 1
        for other in (0.0, 0.3, 1.0):        # piston speed [m/s] or CBV opening ξ
            q = (lambda dp: leakage_terms(dp, other, 0.005, c, 1)) if which == "leakage_terms" \
                else (lambda dp: cbv_flow_terms(dp, other, c, 1))
            assert q(0.0) == 0.0
            for dp in (1e3, 0.5e5, 20e5, 300e5):
                assert q(-dp) == pytest.approx(-q(dp), rel=1e-12, abs=1e-30)
    for k in range(len(names)):              # each positive coefficient flows down the pressure drop
        c = np.zeros(len(names))
        c[k] = 1e-4
        for dp in (0.5e5, 50e5):
            opening = 0.0 if names[k][0].startswith("seat") else 0.6
            q = leakage_terms(dp, 0.1, 0.005, c, 0) if which == "leakage_terms" else cbv_flow_terms(dp, opening, c, 0)
            assert q > 0, names[k][0]


@pytest.mark.parametrize("balance", [-0.5, -0.01, 0.3, 0.9])
def test_flow_force_only_closes_and_vanishes_without_flow(balance):
    """The steady flow force acts on the spring only while oil flows through the valve: with no
    pressure drop (or a reversed one) the opening is the plain eq. 13's, a closed valve stays
    closed, and with flow it closes the valve a little, never opens it."""
    p_load = balance * K_S + P_CR
    plain = cbv_flow(p_load, 0.0, 0.0, PSI, P_CR, K_S, 1e-6, 2e4, 0.0, 0.0, 0.0, 0.0, 0.005, 0.0)[1]
    for p_valve in (p_load, p_load + 10e5):           # no drop, or flow the other way (check-valve side)
        forced = cbv_flow(p_load, p_valve, 0.0, PSI, P_CR, K_S, 1e-6, 2e4, 1.0, 0.5, 0.0, 0.0, 0.005, 0.0)[1]
        assert forced == plain
    with_flow = cbv_flow(p_load, 0.0, 0.0, PSI, P_CR, K_S, 1e-6, 2e4, 1.0, 0.5, 0.0, 0.0, 0.005, 0.0)[1]
    assert with_flow <= plain
    assert (with_flow == 0.0) == (plain == 0.0)
    if 0 < plain:   # ξ·(k_s + K_f·Δp) = balance·k_s, solved here
        assert with_flow == pytest.approx(balance * K_S / (K_S + 0.5 * p_load))


def test_dcv_edge_terms_carry_no_flow_without_a_pressure_drop_and_each_shape_has_its_limit():
    """The DCV's dictionary is flow through each edge: nothing at Δp = 0 and odd in Δp whatever
    the coefficients and the opening; a gain only where the edge is open, a notch only part-open
    (nothing closed or fully open), a leak only where it is closed; the roots are the edge's own
    orifice law, laminar below Δp_t."""
    from hydrolib.components.valve43 import EDGE_TERMS, edge_term
    dp_t = 0.2e5
    rng = np.random.default_rng(7)
    for _ in range(20):
        c = rng.normal(0, 1e-4, len(EDGE_TERMS))
        for edge in range(4):
            for xi in (0.0, 0.3, 1.0):
                assert edge_term(xi, 0.0, dp_t, c, edge) == 0.0
                for dp in (1e3, 0.5e5, 50e5, 300e5):
                    assert edge_term(xi, -dp, dp_t, c, edge) == pytest.approx(-edge_term(xi, dp, dp_t, c, edge), rel=1e-12)

    def one(shape, edge="bt"):
        c = np.zeros(len(EDGE_TERMS))
        c[[n for n, _ in EDGE_TERMS].index(f"{shape}_{edge}")] = 1e-4
        return c
    k = 3   # BT: each edge reads its own three coefficients
    assert edge_term(0.0, 100e5, dp_t, one("gain"), k) == 0.0 and edge_term(1.0, 100e5, dp_t, one("gain"), k) == pytest.approx(1e-4)
    assert edge_term(0.0, 100e5, dp_t, one("notch"), k) == 0.0 == edge_term(1.0, 100e5, dp_t, one("notch"), k)
    assert edge_term(0.5, 100e5, dp_t, one("notch"), k) == pytest.approx(1e-4)
    assert edge_term(1.0, 100e5, dp_t, one("leak"), k) == 0.0 and edge_term(0.0, 100e5, dp_t, one("leak"), k) == pytest.approx(1e-4)
    assert edge_term(1.0, 100e5, dp_t, one("gain", "pa"), k) == 0.0      # another edge's coefficient
    # at 0.05 bar the root is laminar, as the orifice law Q = ξ·Cv·Δp/(Δp² + Δp_t²)^¼ there
    assert edge_term(1.0, 5e3, dp_t, one("gain"), k) == pytest.approx(1e-4 * 5e3 / (5e3 ** 2 + dp_t ** 2) ** 0.25 / 1e7 ** 0.5,
                                                                         rel=0.02)


def test_an_edge_sum_that_would_reverse_an_edge_is_refused_as_implausible():
    """The DCV judges a fitted edge_terms sum on a run: a return edge A→T (the paper's B→T) passing less than nothing
    (a gain below −Cv_BT: the oil would flow from tank into the line) is refused; the same gain
    positive, or a small negative one, is physical."""
    from hydrolib.api import load_model
    from hydrolib.compile.compiler import compile_circuit
    model, values = load_model(CIRCUITS / "crane.yaml")
    model = compile_circuit(model.spec, emit=frozenset({"dcv.edge_terms"}))
    full = 2.0e-6 * 1e7 ** 0.5                      # the crane's Cv_BT at 100 bar [m³/s]
    dcv = model.spec.components["dcv"]
    for gain, physical in ((-2.0 * full, False), (-0.3 * full, True), (0.5 * full, True)):
        th = {**values, "dcv.edge_terms.on": 1.0, "dcv.edge_terms.gain_at": gain}
        sol = simulate(model, 14.0, values=th)
        why = dcv.implausible("edge_terms", lambda n: th.get(f"dcv.edge_terms.{n}", 0.0), sol)
        assert (why == "") == physical, (gain, why)
        if not physical:
            assert "edge AT would flow from low to high pressure" in why
