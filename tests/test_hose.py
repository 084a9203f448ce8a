"""The segmented transmission line (issue 26) against the physics of a hose: the wave speed
√(β/ρ), the quarter-wave organ pipe c/(4L) of a line closed at one end, and the laminar pressure
drop of Hagen-Poiseuille. All expected values are written here from the physical description."""
import math

import numpy as np
import pytest

from hydrolib.read.circuit import loads_circuit
from hydrolib.compile.compiler import compile_circuit
from hydrolib.errors import HydroError
from hydrolib.analyses.linearize import linearize
from hydrolib.solve.simulate import simulate

BETA, RHO, L, D = 1.0e9, 870.0, 10.0, 0.012
C = math.sqrt(BETA / RHO)                       # 1072 m/s


def pipe(n, nu="0 m^2/s", start="100 bar", end="  b: [hose.b]"):
    return f"""
name: pipe
fluid: {{bulk_modulus: {BETA} Pa, density: {RHO} kg/m^3}}
components:
  supply: {{type: supply, pressure: 100 bar}}
  hose: {{type: transmission_line, length: {L} m, inner_diameter: {D * 1e3} mm, segments: {n},
          kinematic_viscosity: {nu}, initial_pressure: {start}}}
  tank: {{type: tank}}
  throttle: {{type: orifice, nominal_flow: 10 l/min, nominal_pressure_drop: 50 bar}}
connections:
  a: [supply.p, hose.a]
{end}
outputs:
  p_b: {{signal: b.p, unit: bar}}
metrics: {{t_end: 0.05 s}}
"""


@pytest.mark.parametrize("n", [10, 40])
def test_a_closed_line_rings_at_the_quarter_wave_frequency(n):
    """Held at a, closed at b, no friction: the first mode at c/(4L) = 26.8 Hz, approached as 1/N²
    (the lumped line's dispersion: 0.1 % at 10 segments, 0.007 % at 40)."""
    model = compile_circuit(loads_circuit(pipe(n).replace("  tank: {type: tank}\n", "").replace(
        "  throttle: {type: orifice, nominal_flow: 10 l/min, nominal_pressure_drop: 50 bar}\n", "")))
    assert model.n_states == 2 * n
    modes = [m for m in linearize(model, {}, 0.0).modes() if m["oscillatory"]]
    f1 = min(m["natural_frequency"] for m in modes) / (2 * math.pi)
    assert f1 == pytest.approx(C / (4 * L), rel=0.2 / n ** 2)
    assert min(m["damping_ratio"] for m in modes) == pytest.approx(0.0, abs=1e-6)   # no friction: no damping


def test_a_pressure_step_reaches_the_closed_end_after_l_over_c_and_doubles():
    """A line at 0 bar opened to 100 bar at a: the front arrives at b after L/c = 9.3 ms, the closed
    end reflects it to twice the step (the water hammer of a closed end), and the held end turns
    it over, so b falls back to 0 at 3 L/c."""
    model = compile_circuit(loads_circuit(pipe(200, start="0 bar").replace("  tank: {type: tank}\n", "").replace(
        "  throttle: {type: orifice, nominal_flow: 10 l/min, nominal_pressure_drop: 50 bar}\n", "")))
    sol = simulate(model, 0.05, t_out=np.linspace(0.0, 0.05, 10001))   # 5 µs: the front's time to 1 %
    p_b = sol["p_b"]
    arrival = sol.t[np.argmax(p_b > 100e5)]          # the front's middle: where p_b passes the step
    assert arrival == pytest.approx(L / C, rel=0.03)
    # from L/c until the wave, turned over at the held end, comes back at 3 L/c: 200 bar (the lumped
    # line rings about it, a lossless ladder's overshoot, so its median is what holds)
    plateau = p_b[(sol.t > 1.2 * L / C) & (sol.t < 2.8 * L / C)]
    assert np.median(plateau) == pytest.approx(200e5, rel=0.03)
    assert np.median(p_b[(sol.t > 3.2 * L / C) & (sol.t < 4.8 * L / C)]) == pytest.approx(0.0, abs=6e5)


def test_a_steady_flow_drops_the_hagen_poiseuille_pressure():
    """Through the line into a throttle to tank: Δp = 128 μ L Q / (π d⁴), μ = ρ ν (ν = 46 mm²/s),
    whatever the number of segments."""
    end = "  b: [hose.b, throttle.a]\n  out: [throttle.b, tank.t]"
    for n in (1, 8):
        model = compile_circuit(loads_circuit(pipe(n, nu="46 mm^2/s", end=end).replace("metrics: {t_end: 0.05 s}",
                                                                                       "metrics: {t_end: 2 s}")))
        sol = simulate(model, 2.0)
        q = sol["hose.flow_b"][-1]
        dp = 100e5 - sol["p_b"][-1]
        assert q > 1e-4 and dp == pytest.approx(128 * RHO * 46e-6 * L * q / (math.pi * D ** 4), rel=1e-3)


def test_segments_must_be_a_whole_number_in_range():
    with pytest.raises(HydroError, match="segments is a whole number"):
        loads_circuit(pipe("2.5"))
    with pytest.raises(HydroError, match="outside the range of 'segments'"):
        loads_circuit(pipe(5000))
