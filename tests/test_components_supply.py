"""Supply and pressure parts of issue 14, each in a small circuit against its textbook answer:
the pilot-operated relief valve, the pressure-compensated flow-control valve, the variable pump
(signal, load sensing, pressure compensator) and the oil's temperature. The answers are worked
out here from the physical description (own formulas, scipy's root finder), not by hydrolib."""
import math

import pytest
from scipy.optimize import brentq

from hydrolib.read.circuit import loads_circuit
from hydrolib.compile.compiler import compile_circuit
from hydrolib.errors import HydroError
from hydrolib.solve.simulate import simulate

from . import test_components as TC

RELIEF = (TC.RELIEF.replace("flow: 30 l/min", "flow: FLOW l/min").replace("type: relief_valve", "type: TYPE")
          .replace("spring_stiffness: 20 bar", "spring_stiffness: KS bar"))   # the direct-acting test's circuit


def _relief(kind, ks, flow):
    text = RELIEF.replace("TYPE", kind).replace("KS", str(ks)).replace("FLOW", str(flow))
    return simulate(compile_circuit(loads_circuit(text)))["p"][-1]


def _characteristic(ks, flow):
    """p at which ξ Cv sqrt(p) = Q, ξ = (p - p_cr)/k_s: the valve's pressure-flow curve, solved here."""
    cv, q = 60 / 60000 / math.sqrt(170e5), flow / 60000
    return brentq(lambda x: min(1.0, (x - 150e5) / (ks * 1e5)) * cv * math.sqrt(x) - q, 150e5, 400e5)


def test_pilot_operated_relief_holds_its_characteristic_and_is_flatter_than_a_direct_one():
    for flow in (15, 45):
        assert _relief("pilot_relief_valve", 3, flow) == pytest.approx(_characteristic(3, flow), abs=0.01e5)
    pilot = _relief("pilot_relief_valve", 3, 45) - _relief("pilot_relief_valve", 3, 15)
    direct = _relief("relief_valve", 20, 45) - _relief("relief_valve", 20, 15)
    assert 0 < pilot < 2.5e5 and direct > 5 * pilot      # the two-stage valve's flat curve


FCV = """
name: fcv_test
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  supply: {type: pressure_source, pressure: 100 bar}
  fcv: {type: flow_control_valve, flow_setting: 20 l/min, compensator_pressure: 6 bar}
  hose: {type: volume, volume: 0.2 l}
  load_orifice: {type: orifice, nominal_flow: 20 l/min, nominal_pressure_drop: 10 bar}
  load: {type: pressure_source, pressure: LOAD bar}
connections:
  inlet: [supply.out, fcv.inlet]
  node: [fcv.outlet, hose.a, load_orifice.a]
  back: [load_orifice.b, load.out]
outputs:
  q: {signal: fcv.flow, unit: l/min}
metrics: {t_end: 0.5 s}
"""


@pytest.mark.parametrize("load", [0, 40, 80])
def test_flow_control_valve_holds_its_setting_whatever_the_load(load):
    sol = simulate(compile_circuit(loads_circuit(FCV.replace("LOAD", str(load)))))
    assert sol["q"][-1] == pytest.approx(20 / 60000, rel=1e-3)


def test_flow_control_valve_below_its_compensator_drop_is_the_orifice_alone():
    """Load 88 bar: 100 - 88 - 10 bar (the load orifice at 20 l/min) leaves 2 bar < Δp_c = 6 bar, so
    Q = Q_set sqrt(Δp/Δp_c) with Δp = 12 bar - (Q/Cv_o)², solved here."""
    sol = simulate(compile_circuit(loads_circuit(FCV.replace("LOAD", "88"))))
    q_set, cv_o = 20 / 60000, 20 / 60000 / math.sqrt(10e5)
    q = brentq(lambda x: q_set * math.sqrt((12e5 - (x / cv_o) ** 2) / 6e5) - x, 1e-6, q_set)
    assert sol["q"][-1] == pytest.approx(q, rel=2e-3) and q < 0.9 * q_set


LS = """
name: ls_test
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  tank: {type: tank}
  pump: {type: variable_pump, control: load_sensing, displacement: 20 cm^3/rev, speed: 1500 rpm,
         volumetric_efficiency: 0.95, margin_pressure: 20 bar, initial_fraction: 0.2}
  hose: {type: volume, volume: 0.5 l}
  meter: {type: orifice, nominal_flow: FLOW l/min, nominal_pressure_drop: 20 bar}
  load: {type: pressure_source, pressure: 100 bar}
connections:
  suction: [tank.t, pump.inlet]
  outlet: [pump.outlet, hose.a, meter.a]
  consumer: [meter.b, load.out, pump.load_sense]
initial: {outlet: 100 bar}
outputs:
  p: {signal: outlet.p, unit: bar}
metrics: {t_end: 2 s}
"""


def test_load_sensing_pump_holds_its_margin_above_the_load_and_delivers_what_the_meter_passes():
    """The metering orifice passes 15 l/min at 20 bar: the LS pump settles where p_out = p_L + margin,
    so Q = 15 l/min, ε = Q / (η_v D n)."""
    sol = simulate(compile_circuit(loads_circuit(LS.replace("FLOW", "15"))))
    assert sol["p"][-1] == pytest.approx(120e5, abs=0.05e5)
    assert sol["pump.flow"][-1] == pytest.approx(15 / 60000, rel=2e-3)
    assert sol["pump.fraction"][-1] == pytest.approx(15 / (0.95 * 20 * 1.5), rel=2e-3)   # 28.5 l/min at ε = 1


def test_load_sensing_pump_at_full_stroke_cannot_hold_its_margin():
    """A meter that would pass 60 l/min at the margin: the pump saturates at ε = 1 (28.5 l/min) and
    the outlet settles where the meter passes that, p_L + 20 bar (28.5/60)² — flow saturation."""
    sol = simulate(compile_circuit(loads_circuit(LS.replace("FLOW", "60"))))
    assert sol["pump.fraction"][-1] == pytest.approx(1.0, abs=1e-3)
    assert sol["p"][-1] == pytest.approx(100e5 + 20e5 * (28.5 / 60) ** 2, abs=0.05e5)


PC = """
name: pc_test
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  tank: {type: tank}
  pump: {type: variable_pump, control: CONTROL, displacement: 20 cm^3/rev, speed: 1500 rpm,
         volumetric_efficiency: 0.95, pressure_setting: 150 bar}
  hose: {type: volume, volume: 0.5 l}
  consumer: {type: orifice, nominal_flow: 10 l/min, nominal_pressure_drop: 150 bar}
  half: {type: step, time: 0 s, initial: 0.5, final: 0.5}
connections:
  suction: [tank.t, pump.inlet]
  outlet: [pump.outlet, hose.a, consumer.a]
  drain: [consumer.b, tank.t2]
  command: [half.out, pump.command]
outputs:
  p: {signal: outlet.p, unit: bar}
metrics: {t_end: 2 s}
"""


def _tank2(text):
    return text.replace("  tank: {type: tank}", "  tank: {type: tank}\n  tank2: {type: tank}").replace(
        "[consumer.b, tank.t2]", "[consumer.b, tank2.t]").replace("[tank.t, pump.inlet]", "[tank.t, pump.inlet]")


def test_pressure_compensated_pump_holds_its_setting_and_a_commanded_pump_its_fraction():
    pc = _tank2(PC.replace("CONTROL", "pressure").replace("  command: [half.out, pump.command]\n", "")
                .replace("  half: {type: step, time: 0 s, initial: 0.5, final: 0.5}\n", ""))
    sol = simulate(compile_circuit(loads_circuit(pc)))
    assert sol["p"][-1] == pytest.approx(150e5, abs=0.05e5)
    assert sol["pump.flow"][-1] == pytest.approx(10 / 60000, rel=2e-3)
    sol = simulate(compile_circuit(loads_circuit(_tank2(PC.replace("CONTROL", "signal")))))
    q = 0.95 * 0.5 * 20e-6 * 25                 # η_v ε D n at 1500 rpm = 25 rev/s
    assert sol["pump.flow"][-1] == pytest.approx(q, rel=1e-3)
    assert sol["p"][-1] == pytest.approx(150e5 * (q / (10 / 60000)) ** 2, rel=2e-3)


def test_a_load_sensing_pump_without_its_ls_line_is_one_error_naming_the_port():
    text = LS.replace("FLOW", "15").replace("[meter.b, load.out, pump.load_sense]", "[meter.b, load.out]")
    with pytest.raises(HydroError, match=r"pump.load_sense' is in no net, and control 'load_sensing' reads it"):
        loads_circuit(text)


CHARGE = """
name: warm_oil
fluid: {bulk_modulus: 1.0e9 Pa, effects: {temperature: {temperature: TEMP degC}}}
components:
  pump: {type: flow_source, flow: 6 l/min}
  hose: {type: volume, volume: 1 l}
connections:
  node: [pump.out, hose.a]
outputs:
  p: {signal: node.p, unit: bar}
metrics: {t_end: 0.1 s}
"""


@pytest.mark.parametrize("celsius", [40, 80, 10])
def test_warm_oil_is_softer_by_its_bulk_modulus_coefficient(celsius):
    """dp/dt = β(T) Q / V with β(T) = β_40 (1 - 0.004 (T - 40 K)): 6 l/min into 1 l for 0.1 s."""
    sol = simulate(compile_circuit(loads_circuit(CHARGE.replace("TEMP", str(celsius)))))
    beta = 1e9 * (1 - 0.004 * (celsius - 40))
    assert sol["p"][-1] == pytest.approx(beta * 1e-4 / 1e-3 * 0.1, rel=1e-6)


def test_walther_viscosity_passes_its_datasheet_points_and_an_iso_vg_46_at_0_c():
    """ISO VG 46 (46 mm²/s at 40 °C, 6.8 at 100 °C): about 500-650 mm²/s at 0 °C in oil makers'
    viscosity-temperature charts; Δp_t, the laminar limit, grows with ν² in the cold."""
    from hydrolib.components.fluid import temperature_factors, walther_viscosity
    assert walther_viscosity(313.15, 313.15, 46e-6, 373.15, 6.8e-6) == pytest.approx(46e-6, rel=1e-9)
    assert walther_viscosity(373.15, 313.15, 46e-6, 373.15, 6.8e-6) == pytest.approx(6.8e-6, rel=1e-9)
    assert 500e-6 < walther_viscosity(273.15, 313.15, 46e-6, 373.15, 6.8e-6) < 650e-6
    beta, dpt = temperature_factors(1.0, 273.15, 313.15, 0.004, 46e-6, 6.8e-6)
    nu0 = walther_viscosity(273.15, 313.15, 46e-6, 373.15, 6.8e-6)
    assert dpt == pytest.approx((nu0 / 46e-6) ** 2) and beta == pytest.approx(1.16)
    assert temperature_factors(0.0, 273.15, 313.15, 0.004, 46e-6, 6.8e-6) == (1.0, 1.0)


STOP = """
name: stop_test
fluid: {bulk_modulus: 1.0e9 Pa}
components:
  body: {type: mass, mass: 10 kg, incline: 90 deg, initial_position: 0.05 m}
  push: {type: force_source, force: PUSH N}
  damper: {type: damper, damping: 50 N*s/m}
  stops: {type: end_stop, lower: 0 m, upper: 0.1 m, stiffness: 1.0e6 N/m, damping: 2000 N*s/m}
connections:
  m: [body.mech, push.mech, damper.mech, stops.mech]
outputs:
  s: {signal: m.s, unit: m}
metrics: {t_end: 3 s}
"""


@pytest.mark.parametrize("push, s_end", [(200.0, 0.1 + (200 - 98.1) / 1e6), (0.0, -98.1 / 1e6)])
def test_end_stops_hold_a_pushed_mass_at_the_penetration_its_net_force_gives(push, s_end):
    """Upward push 200 N against 10 kg: rests on the upper stop compressed by (F - m g)/k; no push:
    falls onto the lower stop, compressed by m g / k. The stops never pull (bounce-free rest)."""
    sol = simulate(compile_circuit(loads_circuit(STOP.replace("PUSH", str(push)))))
    assert sol["s"][-1] == pytest.approx(s_end, abs=1e-7)
    force = sol["stops.force"]
    assert (force <= 1e-9).all() if push else (force >= -1e-9).all()
