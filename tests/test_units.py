"""Angles as quantities (issue 24): pint takes a radian as 1, so a bare '16 cc' or a speed in Hz
would be read 2π off without a word. The rule (hydrolib/units.py, angle_rule): a quantity with an
angle in it takes a value only if its unit names the angle; an angular speed in Hz is revolutions
per second. Expected values are worked out here by hand from the units' definitions."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hydrolib.api import load_model
from hydrolib.analyses.calibrate.writer import format_value
from hydrolib.errors import HydroError
from hydrolib.solve.simulate import simulate
from hydrolib.units import to_si

from .conftest import CIRCUITS

REV = 2 * math.pi          # rad per revolution
D16 = 16e-6 / REV           # 16 cm³ per revolution, in m³/rad
N1500 = 1500 * REV / 60     # 1500 rpm in rad/s


@pytest.mark.parametrize("text, quantity, si", [
    ("16 cm^3/rev", "displacement", D16), ("16 cc/rev", "displacement", D16),
    ("0.016 l/rev", "displacement", D16), ("16 cm^3/rad", "displacement", 16e-6),
    ("1500 rpm", "shaft_speed", N1500), ("25 rev/s", "shaft_speed", N1500), ("25 Hz", "shaft_speed", N1500),
    (f"{N1500!r} rad/s", "shaft_speed", N1500), ("90 deg", "angle", math.pi / 2),
    ("5 Hz", "angular_frequency", 5 * REV), ("60 rpm", "angular_velocity", REV),
    ("0.5 N*m*s/rad", "rotary_damping", 0.5), ("250 N*m", "torque", 250.0), ("3 Hz", "frequency", 3.0),
])
def test_a_value_with_its_angle_is_read_in_si(text, quantity, si):
    assert to_si(text, quantity) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("text, quantity, says", [
    ("16 cc", "displacement", "names no angle"), ("16 cm^3", "displacement", "per revolution or radian"),
    ("25 1/s", "shaft_speed", "names no angle"), ("0.5 N*m*s", "rotary_damping", "names no angle"),
    ("3 rad/s", "frequency", "has an angle in its unit"), ("10 deg", "dimensionless", "has an angle"),
])
def test_a_value_that_misses_its_angle_is_refused(text, quantity, says):
    with pytest.raises(ValueError, match=says):
        to_si(text, quantity)


def _variant(tmp_path, old, new, base="press.yaml"):
    text = (CIRCUITS / base).read_text()
    assert old in text
    path = tmp_path / base
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize("displacement", ["20 cm^3/rev", "20 cc/rev", "0.02 l/rev", f"{20 / REV!r} cm^3/rad"])
@pytest.mark.parametrize("speed", ["1500 rpm", "25 rev/s", "25 Hz", f"{N1500!r} rad/s"])
def test_a_pump_delivers_its_displacement_per_revolution_at_every_spelling(tmp_path, displacement, speed):
    """Q = η_v · V_rev · n: 0.95 · 20 cm³ · 25 rev/s = 475 cm³/s = 28.5 l/min, whatever the units."""
    path = _variant(tmp_path, "displacement: 20 cm^3/rev, speed: 1500 rpm",
                    f"displacement: {displacement}, speed: {speed}")
    model, values = load_model(path)
    sol = simulate(model, 0.01, values)
    assert sol["pump.flow"][0] == pytest.approx(0.95 * 20e-6 * 25, rel=1e-9)


@pytest.mark.parametrize("bad", ["20 cm^3", "20 cc", "20 l"])
def test_a_pump_displacement_without_per_revolution_is_refused_at_its_line(tmp_path, bad):
    path = _variant(tmp_path, "displacement: 20 cm^3/rev", f"displacement: {bad}")
    with pytest.raises(HydroError, match=r"press.yaml:10:\d+: components.pump.displacement: .* names no angle"):
        load_model(path)


@pytest.mark.parametrize("displacement, d_si", [("1000 cm^3/rev", 1e-3 / REV), ("1 l/rev", 1e-3 / REV),
                                                ("1000 cm^3/rad", 1e-3)])
def test_a_motor_holds_its_load_with_the_torque_of_its_displacement(tmp_path, displacement, d_si):
    """The held winch: (p_A - p_B) · D = m g r (1000 kg on a 0.2 m drum; at rest the hydro-mechanical
    loss, which opposes motion, is smoothed to nothing as Coulomb friction is)."""
    path = _variant(tmp_path, "displacement: 1000 cm^3/rev", f"displacement: {displacement}", "winch_lowering.yaml")
    model, values = load_model(path)
    sol = simulate(model, 0.01, values)
    p_b = sol["lower_side.p"][0]
    assert sol["load_side.p"][0] - p_b == pytest.approx(1000 * 9.81 * 0.2 / d_si, rel=1e-6)


def test_a_motor_displacement_that_is_a_bare_volume_is_refused(tmp_path):
    path = _variant(tmp_path, "displacement: 1000 cm^3/rev", "displacement: 1000 cm^3", "winch_lowering.yaml")
    with pytest.raises(HydroError, match="components.motor.displacement: '1000 cm\\^3' names no angle"):
        load_model(path)


def test_ls_lift_at_25_hz_is_the_1500_rpm_result_exactly(tmp_path):
    """The issue's case: a shaft speed of 25 Hz gave 0.0168 m/s instead of 0.0929 m/s."""
    from hydrolib.analyses.metrics import evaluate, read_metrics
    found = {}
    for speed in ("1500 rpm", "25 Hz"):
        path = _variant(tmp_path, "speed: 1500 rpm", f"speed: {speed}", "ls_lift.yaml")
        model, values = load_model(path)
        found[speed] = evaluate(simulate(model, None, values), read_metrics(model))
    assert found["25 Hz"] == found["1500 rpm"]
    assert found["25 Hz"]["v_lift"] == pytest.approx(0.0929, abs=5e-4)


@pytest.mark.parametrize("where, old, new, says", [
    ("a rotary inertia's damping", "drum: {type: winch_drum, radius: 0.2 m,",
     "drum: {type: winch_drum, viscous_friction: 2 N*m*s, radius: 0.2 m,", "viscous_friction: '2 N\\*m\\*s' names no angle"),
    ("a circuit parameter bound to a displacement", "displacement: 1000 cm^3/rev",
     "displacement: $disp", "circuit parameter 'disp' is a volume, 'displacement' needs a displacement"),
    ("an output of a shaft speed in Hz", "outputs:\n", "outputs:\n  n: {signal: drum.speed, unit: Hz}\n",
     "outputs.n.unit: 'Hz': Hz is ambiguous for a shaft speed"),
])
def test_an_angle_missing_anywhere_in_the_file_is_named(tmp_path, where, old, new, says):
    path = _variant(tmp_path, old, new, "winch_lowering.yaml")
    if "$disp" in new:
        path.write_text(path.read_text().replace("  load: {value: 1000 kg", "  disp: {value: 1000 cm^3}\n  load: {value: 1000 kg"))
    with pytest.raises(HydroError, match=says):
        load_model(path)


def test_a_bound_displacement_per_revolution_is_read_per_revolution(tmp_path):
    path = _variant(tmp_path, "displacement: 1000 cm^3/rev", "displacement: $disp", "winch_lowering.yaml")
    path.write_text(path.read_text().replace("  load: {value: 1000 kg", "  disp: {value: 1 l/rev}\n  load: {value: 1000 kg"))
    model, values = load_model(path)
    assert model.value(model.theta(values), "motor.displacement") == pytest.approx(1e-3 / REV, rel=1e-12)


def test_a_data_column_of_a_shaft_speed_in_hz_is_refused(tmp_path):
    from hydrolib.analyses.calibrate.data import load_experiment
    path = _variant(tmp_path, "outputs:\n", "outputs:\n  n: {signal: drum.speed, unit: rpm}\n", "winch_lowering.yaml")
    model, _ = load_model(path)
    data = tmp_path / "d.csv"
    data.write_text("time [s],n [Hz]\n" + "".join(f"{t / 10},{t}\n" for t in range(20)))
    with pytest.raises(HydroError, match=r"d.csv:1: column 'n': unit 'Hz' and 'rad/s' differ by an angle"):
        load_experiment(model, data)
    data.write_text("time [s],n [rev/s]\n" + "".join(f"{t / 10},{t}\n" for t in range(20)))
    exp = load_experiment(model, data)
    np.testing.assert_allclose(exp.outputs["n"], REV * np.arange(20.0))


def test_a_unit_with_an_offset_is_refused_not_scaled(tmp_path):
    """20 degC by pint's factor alone would be 5483 K: a data column or an output in degC is refused
    with its file and line; K reads as K."""
    from hydrolib.read.data import read_data
    data = tmp_path / "d.csv"
    data.write_text("time [s],T [degC]\n" + "".join(f"{t / 10},20\n" for t in range(5)))
    with pytest.raises(HydroError, match=r"d.csv:1: column 'T': 'degC' does not start at SI's zero"):
        read_data(data)
    data.write_text("time [s],T [K]\n" + "".join(f"{t / 10},293.15\n" for t in range(5)))
    assert read_data(data)["T"][1] == pytest.approx(293.15)
    path = _variant(tmp_path, "outputs:\n", "outputs:\n  p_c: {signal: piston_side.p, unit: degC}\n", "crane.yaml")
    with pytest.raises(HydroError, match=r"crane.yaml:\d+.*degC"):
        load_model(path)


# --- a value hydro writes is the number it reads back ----------------------------------------------


@settings(max_examples=300, deadline=None)
@given(value=st.floats(min_value=1e-12, max_value=1e12, allow_nan=False, allow_infinity=False),
       quantity=st.sampled_from(["pressure", "flow", "length", "force", "displacement", "shaft_speed",
                                 "flow_coefficient", "leakage_coefficient", "dimensionless", "volume", "damping"]))
def test_a_calibrated_value_reads_back_as_the_same_float(value, quantity):
    """The calibrated file writes each fit in its engineering unit with as few digits as read back
    exactly (the fresh-clone failure: 3.299344741 written as 3.29934)."""
    text = format_value(value, quantity)
    assert (text if isinstance(text, float) else to_si(text, quantity)) == value


@pytest.mark.parametrize("unit, says", [("nan", "not a unit hydro can convert by a factor"),
                                        ("degC", "does not start at SI's zero")])
def test_an_input_unit_that_does_not_convert_is_refused_when_the_circuit_compiles(tmp_path, unit, says):
    """An input's unit is checked with the circuit, as an output's: 'nan' there once reached the
    result file's writer as a traceback, after the whole run (hypothesis found it)."""
    import re
    text = (CIRCUITS / "cbv_bench.yaml").read_text().replace("  Q: {net: Q, unit: l/min}", f"  Q: {{net: Q, unit: {unit}}}")
    path = tmp_path / "bench.yaml"
    path.write_text(text)
    with pytest.raises(HydroError, match=rf"bench.yaml:\d+:\d+: inputs.Q.unit: .*{re.escape(says)}"):
        load_model(path)
