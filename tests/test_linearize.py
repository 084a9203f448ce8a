"""hydro linearize: modes and frequency response against analytic answers, and the crane's
hydraulic natural frequency against the sizing rule of Fig. 9 (issue 16)."""
import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from cli.main import app
from hydrolib.api import load_model
from hydrolib.read.circuit import load_circuit, loads_circuit
from hydrolib.compile.compiler import compile_circuit
from hydrolib.analyses.linearize import frequency_response, linearize
from hydrolib.analyses.sizing import size_circuit

from . import test_components as TC
from .conftest import CIRCUITS

MSD = TC.MSD.replace("stiffness: 4000 N/m}", "stiffness: 4000 N/m, free_position: 0.1 m}")   # at rest at 0.1 m


def test_a_mass_spring_damper_has_its_textbook_mode_and_frequency_response():
    """ω_n = √(k/m) = 20 rad/s, ζ = c / (2√(km)) = 0.05; G(s) = 1/(m s² + c s + k) from force to s."""
    model = compile_circuit(loads_circuit(MSD))
    lin = linearize(model, {}, 0.0)
    (mode,) = [m for m in lin.modes() if m["oscillatory"]]
    assert mode["natural_frequency"] == pytest.approx(20.0, rel=1e-6)
    assert mode["damping_ratio"] == pytest.approx(0.05, rel=1e-6)
    w = np.array([0.1, 5.0, 20.0, 80.0])
    g = frequency_response(lin, "push.force", "s", w)
    np.testing.assert_allclose(g, 1 / (10 * (1j * w) ** 2 + 20 * 1j * w + 4000), rtol=1e-5)


def test_the_crane_at_rest_at_half_stroke_rings_at_the_sizing_rules_frequency():
    """CBV and DCV closed: the boom on the oil springs of both chambers, ω_sys of Fig. 9 (eq. 26-29
    section) at s = 0.5 m for the 5000 kg load; linearised within 10 % (measured: 1 %)."""
    nf = size_circuit(load_circuit(CIRCUITS / "crane.yaml"))[2]["natural_frequency"]
    expect = float(np.interp(0.5, nf["stroke"], nf["curves"][5000.0]))
    model, values = load_model(CIRCUITS / "crane.yaml", {"boom.initial_stroke": "0.5 m",
                                                         "reference.initial_position": "0.5 m"})
    modes = [m for m in linearize(model, values, 0.0).modes() if m["oscillatory"] and "piston_side.p" in m["states"]]
    assert modes[0]["natural_frequency"] == pytest.approx(expect, rel=0.10)
    assert 0 < modes[0]["damping_ratio"] < 1


def test_the_command_writes_the_modes_and_a_bode_plot_and_refuses_a_time_outside(tmp_path):
    r = CliRunner().invoke(app, ["linearize", str(CIRCUITS / "meter_out.yaml"), "--at", "1.0", "--input", "cv",
                                 "--output", "v", "--out", str(tmp_path), "--json", str(tmp_path / "l.json")])
    assert r.exit_code == 0, r.output
    payload = json.loads((tmp_path / "l.json").read_text())
    assert {"natural_frequency", "damping_ratio", "states"} <= set(payload["modes"][0])
    assert (tmp_path / "bode.png").stat().st_size > 10_000
    # lowering at the orifice speed v = -Cv sqrt(m g / A_p) / A_p: between the slow volume mode and
    # the 61 rad/s hydraulic one the response is that slope, ∂v/∂Cv = -sqrt(m g / A_p) / A_p (phase 180°)
    fr = payload["frequency_response"]
    i = int(np.argmin(np.abs(np.array(fr["omega"]) - 3.0)))
    a_p = math.pi / 4 * 0.08 ** 2
    assert fr["magnitude"][i] == pytest.approx(math.sqrt(2000 * 9.81 / a_p) / a_p, rel=0.02)
    assert math.cos(math.radians(fr["phase_deg"][i])) < -0.99
    r = CliRunner().invoke(app, ["linearize", str(CIRCUITS / "meter_out.yaml"), "--at", "99"])
    assert r.exit_code == 2 and "meter_out.yaml:" in r.output and "outside the simulated time" in r.output


def test_the_damping_screen_says_which_crane_designs_oscillate_by_themselves():
    """At the constant-speed lowering's operating point (t = 18 s, geometry frozen), the paper's
    initial design ψ = 3, Cv_BT = 2e-6 is unstable (ζ < 0: a limit cycle, O = 133 864 bar²·s), a
    narrow return edge or ψ = 1 is stable (ζ > 0) and oscillates several times less (eq. 31)."""
    from hydrolib.analyses.linearize import least_damping
    from hydrolib.analyses.metrics import solution_metrics
    from hydrolib.solve.simulate import simulate as run
    model, values = load_model(CIRCUITS / "crane.yaml")
    designs = {"paper": {"psi": 3.0, "cv_bt": 2e-6}, "dcv": {"psi": 5.0, "cv_bt": 0.7e-6},
               "classical": {"psi": 1.0, "cv_bt": 2e-6}}
    zeta = {k: least_damping(model, {**values, **d}, 18.0) for k, d in designs.items()}
    o = {k: solution_metrics(run(model, values={**values, **d}))["oscillation"] for k, d in designs.items()}
    assert zeta["paper"] < 0 < min(zeta["dcv"], zeta["classical"]), zeta
    assert o["paper"] > 5 * max(o["dcv"], o["classical"]), o


def test_a_pure_integral_is_a_zero_mode_not_an_instability(tmp_path):
    """At 11.25 s the crane's unused error integral (K_i = 0) and the boom angle it integrates form a
    Jordan block whose rounding put a 1.7e-4 rad/s eigenvalue on the unstable side: reported as
    'the state is unstable'. The integral is a zero mode exactly; the slow angle mode (e-folding of
    hours, against a 25 s cycle) is a drift, not an instability."""
    r = CliRunner().invoke(app, ["linearize", str(CIRCUITS / "crane.yaml"), "--at", "11.25", "--out", str(tmp_path),
                                 "--json", str(tmp_path / "l.json")])
    assert r.exit_code == 0, r.output
    assert "unstable" not in r.output and "a drift, not an instability" in r.output
    modes = json.loads((tmp_path / "l.json").read_text())["modes"]
    integral = next(m for m in modes if m["states"] == ["controller.error_integral"])
    assert integral["zero"] and integral["natural_frequency"] == 0.0
    assert all(m["damping_ratio"] >= 0 or m["zero"] or m["drift"] for m in modes)
    assert any(m["oscillatory"] and 0 < m["damping_ratio"] < 1 for m in modes)   # the hydraulic mode stays


def test_a_circuit_without_states_has_no_modes_and_a_static_gain(tmp_path):
    """The friction bench holds a chamber at a pressure: F = p A_p (1 - C_p) while the rod slides
    (eq. 8-9, C_p = 0.02): F follows p at once, G = 0.98 A_p at every ω."""
    r = CliRunner().invoke(app, ["linearize", str(CIRCUITS / "friction_bench.yaml"), "--input", "chamber.pressure",
                                 "--output", "F", "--out", str(tmp_path), "--json", str(tmp_path / "l.json")])
    assert r.exit_code == 0, r.output
    res = json.loads((tmp_path / "l.json").read_text())
    model, _ = load_model(CIRCUITS / "friction_bench.yaml")
    d = model.value(model.theta(), "cylinder.piston_diameter")
    assert res["modes"] == [] and np.allclose(res["frequency_response"]["magnitude"],
                                                  0.98 * math.pi / 4 * d ** 2, rtol=1e-5)
