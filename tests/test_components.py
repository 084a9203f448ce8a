"""New components, each in a small circuit against its textbook answer (issue 14)."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from hydrolib.read.circuit import loads_circuit
from hydrolib.compile.compiler import compile_circuit
from hydrolib.solve.simulate import simulate

RELIEF = """
name: relief_test
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  pump: {type: flow_source, flow: 30 l/min}
  hose: {type: volume, volume: 0.5 l}
  relief: {type: relief_valve, crack_pressure: 150 bar, spring_stiffness: 20 bar, nominal_flow: 60 l/min,
           nominal_pressure_drop: 170 bar}
  tank: {type: tank}
connections:
  line: [pump.out, hose.a, relief.P]
  drain: [relief.T, tank.t]
outputs:
  p: {signal: line.p, unit: bar}
metrics: {t_end: 1 s}
"""


def test_relief_valve_holds_the_pressure_its_characteristic_gives_at_the_flow():
    """Steady: Q = ξ Cv sqrt(p), ξ = (p - p_cr)/k_s (the pressure-flow characteristic), solved here."""
    sol = simulate(compile_circuit(loads_circuit(RELIEF)))
    cv = 60 / 60000 / math.sqrt(170e5)
    q = 30 / 60000
    p = brentq(lambda x: min(1.0, (x - 150e5) / 20e5) * cv * math.sqrt(x) - q, 150e5, 200e5)
    assert sol["p"][-1] == pytest.approx(p, abs=0.01e5)
    assert 150e5 < sol["p"][-1] < 170e5                    # above cracking, within the override


ACCU = """
name: accu_test
fluid: {bulk_modulus: 1.0e9 Pa}
components:
  pump: {type: flow_source, flow: 6 l/min}
  accu: {type: accumulator, gas_volume: 2 l, precharge_pressure: 50 bar, polytropic_exponent: 1.4,
         port_volume: 0.01 l}
connections:
  node: [pump.out, accu.a]
initial: {node: 50.5 bar}
outputs:
  p: {signal: node.p, unit: bar}
metrics: {t_end: 10 s}
"""


def test_accumulator_charges_along_the_polytropic_law():
    """Oil in = V0 (1 - (p0/p)^(1/n)), pressures absolute: p = p0 / (1 - V_oil/V0)^n, with
    V_oil = the oil at the start plus Q t (0.9 l of oil into a 2 l accumulator precharged to 50 bar)."""
    sol = simulate(compile_circuit(loads_circuit(ACCU)))
    q, v0, p0, n = 6 / 60000, 2e-3, 51e5, 1.4            # p0 absolute
    v_start = v0 * (1 - (p0 / 51.5e5) ** (1 / n))        # oil already in at the initial 50.5 bar gauge
    for t in (2.0, 5.0, 9.0):
        k = int(round(t * 1000))
        v_oil = v_start + q * t
        expect = p0 / (1 - v_oil / v0) ** n - 1e5       # gauge
        assert sol["p"][k] == pytest.approx(expect, rel=0.01), t
    assert sol["accu.oil_volume"][9000] == pytest.approx(v_start + q * 9.0, rel=0.01)


PUMP_MOTOR = """
name: pump_motor
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  tank: {type: tank}
  pump: {type: pump, displacement: 20 cm^3/rev, speed: 1500 rpm, volumetric_efficiency: 0.95,
         hydromechanical_efficiency: 0.9}
  hose: {type: volume, volume: 1 l}
  motor: {type: hydraulic_motor, displacement: 50 cm^3/rev, hydromechanical_efficiency: 0.92,
          leakage_coefficient: 0.05 l/min/bar}
  drum: {type: rotary_inertia, inertia: 0.5 kg*m^2, viscous_friction: 2 N*m*s/rad}
connections:
  suction: [tank.t, pump.inlet, motor.B]
  line: [pump.outlet, hose.a, motor.A]
  shaft: [motor.shaft, drum.shaft]
outputs:
  p: {signal: line.p, unit: bar}
  n: {signal: shaft.speed, unit: rpm}
metrics: {t_end: 8 s}
"""


def test_pump_drives_a_motor_to_the_speed_flow_and_torque_balance():
    """Steady (Merritt): pump flow η_v D_p n = D_m ω + C_l p, torque η_hm D_m p = b ω; solved here
    for ω and p, and the pump's drive torque D_p p / η_hm."""
    model = compile_circuit(loads_circuit(PUMP_MOTOR))
    sol = simulate(model)
    d_p, d_m = 20e-6 / (2 * math.pi), 50e-6 / (2 * math.pi)
    q = 0.95 * d_p * 1500 * 2 * math.pi / 60
    c_l, b, eta = 0.05 / 60000 / 1e5, 2.0, 0.92
    # q = d_m w + c_l p and eta d_m p = b w  ->  w = eta d_m p / b
    p = q / (d_m * eta * d_m / b + c_l)
    w = eta * d_m * p / b
    assert sol["shaft.speed"][-1] == pytest.approx(w, rel=2e-3)
    assert sol["p"][-1] == pytest.approx(p, rel=2e-3)                  # SI inside: Pa
    assert sol["pump.torque"][-1] == pytest.approx(d_p * p / 0.9, rel=2e-3)
    assert sol["pump.flow"][-1] == pytest.approx(q, rel=1e-9)


def test_a_pump_without_a_speed_source_and_a_rotary_port_on_a_hydraulic_net_are_refused():
    from hydrolib.errors import HydroError
    with pytest.raises(HydroError, match="no speed source"):
        compile_circuit(loads_circuit(PUMP_MOTOR.replace(" speed: 1500 rpm,", "")))
    with pytest.raises(HydroError, match="mixes hydraulic and rotary"):
        compile_circuit(loads_circuit(PUMP_MOTOR.replace("  shaft: [motor.shaft, drum.shaft]",
                                                         "  shaft: [motor.shaft, drum.shaft, hose.a]")
                                      .replace("  line: [pump.outlet, hose.a, motor.A]", "  line: [pump.outlet, motor.A]")))


LOOP = """
name: p_loop
fluid: {bulk_modulus: 1.0e9 Pa}
components:
  setpoint: {type: step, time: 0.1 s, initial: 0, final: 1}
  pid: {type: pid, kp: KP, ki: KI, kd: 0, lower: -LIM, upper: LIM}
  plant: {type: integrator, gain: 1}
connections:
  r: [setpoint.out, pid.reference]
  y: [plant.out, pid.measurement]
  u: [pid.out, plant.in]
outputs:
  y: {signal: y, unit: "-"}
metrics: {t_end: 6 s}
"""


def _loop(kp, ki, lim):
    text = LOOP.replace("KP", str(kp)).replace("KI", str(ki)).replace("LIM", str(lim))
    return simulate(compile_circuit(loads_circuit(text)))


def test_p_control_of_an_integrator_is_first_order_and_saturation_makes_it_ramp():
    """y' = clip(kp (r - y)): unsaturated y = 1 - exp(-kp t); with |u| ≤ 0.5 it ramps at 0.5 until
    kp (1 - y) = 0.5, then decays exponentially (the integrator closes the loop through its state)."""
    kp = 4.0
    sol = _loop(kp, 0, 1e9)
    t = sol.t - 0.1
    k = t > 0
    assert np.allclose(sol["y"][k], 1 - np.exp(-kp * t[k]), atol=2e-3)
    sol = _loop(kp, 0, 0.5)
    y_knee = 1 - 0.5 / kp                                        # where the saturation lets go
    t_knee = y_knee / 0.5
    for tk in (0.2, 0.8, 1.5, 2.5):
        expect = 0.5 * tk if tk < t_knee else 1 - (1 - y_knee) * math.exp(-kp * (tk - t_knee))
        assert sol["y"][int(round((tk + 0.1) * 1000))] == pytest.approx(expect, abs=3e-3), tk


def test_pi_with_anti_windup_does_not_overshoot_far_when_saturated():
    """A PI on an integrator saturated at ±0.5: with clamping the integral stays near what the
    steady state needs (zero), so the overshoot stays small; the error ends at zero."""
    sol = _loop(4.0, 4.0, 0.5)
    assert sol["y"][-1] == pytest.approx(1.0, abs=1e-3)
    assert sol["y"].max() < 1.1
    assert abs(sol["pid.integral"][-1]) < 0.05


MSD = """
name: msd
fluid: {bulk_modulus: 1.0e9 Pa}
components:
  body: {type: mass, mass: 10 kg, incline: 0 deg, initial_position: 0.1 m}
  spring: {type: spring, stiffness: 4000 N/m}
  damper: {type: damper, damping: 20 N*s/m}
  push: {type: force_source, force: 0 N}
connections:
  m: [body.mech, spring.mech, damper.mech, push.mech]
outputs:
  s: {signal: m.s, unit: m}
metrics: {t_end: 2 s}
"""


def test_mass_spring_damper_rings_at_its_damped_natural_frequency():
    """s = s0 e^(-ζωt)(cos ω_d t + ζ/√(1-ζ²) sin ω_d t), ω = √(k/m), ζ = c/(2√(km)), horizontal."""
    sol = simulate(compile_circuit(loads_circuit(MSD)))
    w = math.sqrt(4000 / 10)
    z = 20 / (2 * math.sqrt(4000 * 10))
    wd = w * math.sqrt(1 - z * z)
    t = sol.t
    expect = 0.1 * np.exp(-z * w * t) * (np.cos(wd * t) + z / math.sqrt(1 - z * z) * np.sin(wd * t))
    assert np.allclose(sol["s"], expect, atol=1e-5)


def test_a_force_on_a_damper_gives_the_steady_speed_f_over_c_and_a_slope_adds_gravity():
    text = MSD.replace("  spring: {type: spring, stiffness: 4000 N/m}\n", "").replace("spring.mech, ", "") \
              .replace("force: 0 N", "force: 100 N").replace("incline: 0 deg", "incline: 30 deg") \
              .replace("t_end: 2 s", "t_end: 6 s")     # 12 time constants m/c
    sol = simulate(compile_circuit(loads_circuit(text)))
    v = np.gradient(sol["s"], sol.t)
    assert v[-1] == pytest.approx((100 - 10 * 9.81 * 0.5) / 20, rel=1e-3)   # (F - m g sin 30°) / c


ONOFF = """
name: onoff
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  supply: {type: supply, pressure: 100 bar}
  tank: {type: tank}
  valve: {type: on_off_valve, nominal_flow: 30 l/min, nominal_pressure_drop: 5 bar, switching_time: 20 ms}
  command: {type: step, time: 0.1 s, initial: 0, final: 1}
connections:
  p: [supply.p, valve.a]
  t: [valve.b, tank.t]
  c: [command.out, valve.command]
outputs:
  q: {signal: valve.flow, unit: l/min}
metrics: {t_end: 0.3 s}
"""


def test_on_off_valve_opens_with_its_switching_time_to_its_orifice_flow():
    sol = simulate(compile_circuit(loads_circuit(ONOFF)))
    cv = 30 / 60000 / math.sqrt(5e5)
    full = cv * math.sqrt(100e5)
    assert abs(sol["q"][50]) < 1e-12                               # shut before the command
    for dt in (0.01, 0.02, 0.06):
        k = int(round((0.1 + dt) * 1000))
        assert sol["q"][k] == pytest.approx(full * (1 - math.exp(-dt / 0.02)), rel=2e-3), dt


REDUCER = """
name: reducer
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  supply: {type: supply, pressure: 200 bar}
  prv: {type: pressure_reducing_valve, setting: 50 bar, spring_stiffness: 5 bar, nominal_flow: 40 l/min,
        nominal_pressure_drop: 10 bar}
  hose: {type: volume, volume: 0.5 l}
  user: {type: orifice, nominal_flow: 20 l/min, nominal_pressure_drop: 40 bar}
  tank: {type: tank}
connections:
  p: [supply.p, prv.P]
  reduced: [prv.A, hose.a, user.a]
  t: [user.b, tank.t]
outputs:
  pr: {signal: reduced.p, unit: bar}
metrics: {t_end: 1 s}
"""


def test_pressure_reducing_valve_holds_just_below_its_setting_at_the_consumers_flow():
    """Steady: the consumer's orifice takes Q = Cv_u sqrt(p_A); the valve passes it with
    ξ = (p_set - p_A)/k_s: both solved here for p_A (a little below the 50 bar setting)."""
    sol = simulate(compile_circuit(loads_circuit(REDUCER)))
    cv, cu = 40 / 60000 / math.sqrt(10e5), 20 / 60000 / math.sqrt(40e5)
    pa = brentq(lambda p: min(1, max(0, (50e5 - p) / 5e5)) * cv * math.sqrt(200e5 - p) - cu * math.sqrt(p), 1e5, 50e5)
    assert sol["pr"][-1] == pytest.approx(pa, abs=0.01e5)
    assert 45e5 < pa < 50e5


SHUTTLE = """
name: shuttle
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  a: {type: pressure_source}
  b: {type: pressure_source, pressure: 60 bar}
  sv: {type: shuttle_valve, flow_coefficient: 1e-7 m^3/s/Pa^0.5}
  ls: {type: volume, volume: 0.1 l}
  ramp: {type: profile, points: [[0 s, 20 bar], [1 s, 20 bar], [2 s, 100 bar], [3 s, 100 bar]]}
connections:
  pa: [a.out, sv.A]
  pb: [b.out, sv.B]
  pc: [sv.C, ls.a]
  ra: [ramp.out, a.value]
outputs:
  pc: {signal: pc.p, unit: bar}
metrics: {t_end: 3 s}
"""


def test_shuttle_valve_passes_the_higher_pressure():
    sol = simulate(compile_circuit(loads_circuit(SHUTTLE)))
    assert sol["pc"][900] == pytest.approx(60e5, abs=0.05e5)      # B is higher
    assert sol["pc"][-1] == pytest.approx(100e5, abs=0.05e5)      # then A


POCV = """
name: pocv
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  tank: {type: tank}
  pocv: {type: pilot_check_valve, pilot_ratio: 4, crack_pressure: 2 bar, spring_stiffness: 2 bar,
         flow_coefficient: 2e-7 m^3/s/Pa^0.5}
  cylinder: {type: cylinder, piston_diameter: 63 mm, rod_diameter: 36 mm, stroke: 1 m,
             piston_dead_volume: 0.2 l, rod_dead_volume: 0.2 l}
  load: {type: mass, mass: 1000 kg, initial_position: 0.5 m}
  pilot: {type: pressure_source}
  x: {type: profile, points: [[0 s, 0 bar], [1 s, 0 bar], [1.2 s, 30 bar], [3 s, 30 bar]]}
connections:
  drain: [tank.t, pocv.inlet]
  piston_side: [pocv.outlet, cylinder.piston]
  rod_side: [tank2.t, cylinder.rod]
  rod: [cylinder.mech, load.mech]
  px: [pilot.out, pocv.pilot]
  xs: [x.out, pilot.value]
initial: {piston_side: hold}
outputs:
  s: {signal: rod.s, unit: m}
  v: {signal: rod.v, unit: m/s}
metrics: {t_end: 3 s}
"""


def test_pilot_operated_check_holds_a_load_until_piloted_then_lets_it_down():
    """Held: shut, no drift. Piloted at 30 bar (ψ p_x = 120 bar ≫ p_load + p_cr): fully open,
    the load sinks at A_p |v| = Cv sqrt(p_load), p_load = m g / A_p."""
    sol = simulate(compile_circuit(loads_circuit(POCV.replace("  tank: {type: tank}", "  tank: {type: tank}\n  tank2: {type: tank}"))))
    a = math.pi / 4 * 0.063 ** 2
    assert abs(sol["s"][900] - 0.5) < 1e-6
    v = -2e-7 * math.sqrt(1000 * 9.81 / a) / a
    assert sol["v"][2800] == pytest.approx(v, rel=5e-3)


V43 = """
name: v43
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  supply: {type: supply, pressure: 200 bar}
  tank: {type: tank}
  a: {type: pressure_source, pressure: 50 bar}
  b: {type: pressure_source, pressure: 10 bar}
  valve: {type: valve_4_3, rated_flow: 40 l/min, rated_pressure_drop: 7 bar, overlap: 0.1, centre: CENTRE,
          compensator: COMP, centre_flow_coefficient: 1e-7 m^3/s/Pa^0.5}
  u: {type: step, time: 0 s, initial: U, final: U}
connections:
  p: [supply.p, valve.P]
  t: [tank.t, valve.T]
  pa: [a.out, valve.A]
  pb: [b.out, valve.B]
  cmd: [u.out, valve.command]
outputs:
  qa: {signal: valve.flow_pa, unit: l/min}
metrics: {t_end: 0.5 s}
"""


def _v43(u, centre="closed", comp="inlet"):
    text = V43.replace("CENTRE", centre).replace("COMP", comp).replace("U", str(u))
    return simulate(compile_circuit(loads_circuit(text)))


def test_4_3_valve_u_positive_opens_p_to_a_and_b_to_t_compensated():
    """ISO: u = 0.6 on a 10 % overlap gives ξ = 0.5/0.9; compensated, Q_PA = ξ Q_rated whatever
    p_A; B→T passes ξ Cv sqrt(p_B)."""
    sol = _v43(0.6)
    xi, cv = 0.5 / 0.9, 40 / 60000 / math.sqrt(7e5)
    assert sol["valve.flow_pa"][-1] == pytest.approx(xi * 40 / 60000, rel=1e-3)
    assert sol["valve.flow_bt"][-1] == pytest.approx(xi * cv * math.sqrt(10e5), rel=1e-3)
    assert abs(sol["valve.flow_pb"][-1]) < 1e-12 and abs(sol["valve.flow_pt"][-1]) < 1e-12
    unc = _v43(0.6, comp="none")                       # without it, the full 150 bar drop
    assert unc["valve.flow_pa"][-1] == pytest.approx(xi * cv * math.sqrt(150e5), rel=1e-3)


def test_4_3_valve_return_edges_follow_the_metering_cv_until_given():
    """flow_coefficient_at/_bt take flow_coefficient's value unless the file gives them (the crane's
    machined return edge), and follow it when it is set after loading (a fit, an optimisation)."""
    xi, cv = 0.5 / 0.9, 40 / 60000 / math.sqrt(7e5)
    model = compile_circuit(loads_circuit(V43.replace("CENTRE", "closed").replace("COMP", "inlet").replace("U", "0.6")))
    sol = simulate(model, values={"valve.flow_coefficient": 2 * cv})
    assert sol["valve.flow_bt"][-1] == pytest.approx(2 * xi * cv * math.sqrt(10e5), rel=1e-3)
    own = V43.replace("compensator: COMP,", "compensator: COMP, flow_coefficient_bt: 1e-7 m^3/s/Pa^0.5,")
    sol = simulate(compile_circuit(loads_circuit(own.replace("CENTRE", "closed").replace("COMP", "inlet")
                                                 .replace("U", "0.6"))), values={"valve.flow_coefficient": 2 * cv})
    assert sol["valve.flow_bt"][-1] == pytest.approx(xi * 1e-7 * math.sqrt(10e5), rel=1e-3)
    assert sol["valve.flow_pa"][-1] == pytest.approx(2 * xi * 40 / 60000, rel=1e-3)   # p0 across, 2 Cv


def test_4_3_valve_u_negative_mirrors_u_positive():
    """ISO's mirror: u < 0 opens P→B and A→T by the same law (B at 10 bar, A at 50 bar)."""
    sol = _v43(-0.6)
    xi, cv = 0.5 / 0.9, 40 / 60000 / math.sqrt(7e5)
    assert sol["valve.flow_pb"][-1] == pytest.approx(xi * 40 / 60000, rel=1e-3)
    assert sol["valve.flow_at"][-1] == pytest.approx(xi * cv * math.sqrt(50e5), rel=1e-3)
    assert abs(sol["valve.flow_pa"][-1]) < 1e-12 and abs(sol["valve.flow_bt"][-1]) < 1e-12


@pytest.mark.parametrize("centre, pt, at, bt", [("closed", 0, 0, 0), ("open", 1, 1, 1), ("tandem", 1, 0, 0),
                                                 ("float", 0, 1, 1)])
def test_4_3_valve_centres_connect_what_iso_1219_says(centre, pt, at, bt):
    sol = _v43(0.0, centre)
    cc = 1e-7
    # √Δp, less the laminar blend of eq. 4 (1e-4 at 10 bar)
    assert sol["valve.flow_pt"][-1] == pytest.approx(pt * cc * math.sqrt(200e5), rel=3e-4, abs=1e-12)
    assert sol["valve.flow_at"][-1] == pytest.approx(at * cc * math.sqrt(50e5), rel=3e-4, abs=1e-12)
    assert sol["valve.flow_bt"][-1] == pytest.approx(bt * cc * math.sqrt(10e5), rel=3e-4, abs=1e-12)


def test_a_centre_that_does_not_exist_is_one_error_at_its_line():
    from hydrolib.errors import HydroError
    with pytest.raises(HydroError, match=r"<string>:\d+:\d+: components.valve.centre: .* no centre 'opn'.*did you mean 'open'"):
        loads_circuit(V43.replace("CENTRE", "opn").replace("COMP", "inlet").replace("U", "0"))
