"""lugre_friction (issue 28) at its limits, against the closed forms of the model's own equations
written here: sliding steadily it is the static Stribeck law g(v) + σ2·v; from rest, at a constant
small speed, the bristles deflect as z(x) = (g/σ0)(1 − exp(−σ0·x/g)) (pre-sliding: a spring σ0 for
x ≪ g/σ0); with F_s = F_c it is Coulomb friction."""
import math

import numpy as np
import pytest

from hydrolib.api import load_model
from hydrolib.solve.simulate import simulate

F_C, F_S, V_S, SIGMA0, SIGMA1, SIGMA2 = 60.0, 100.0, 0.01, 1e6, 1e3, 200.0


def bench(tmp_path, velocity: str, f_s: float = F_S, t_end: float = 0.5):
    text = f"""name: lugre_bench
fluid: {{bulk_modulus: 1.0e9 Pa}}
components:
  seal: {{type: lugre_friction, coulomb_force: {F_C} N, static_force: {f_s} N, stribeck_speed: {V_S} m/s,
          bristle_stiffness: {SIGMA0} N/m, bristle_damping: {SIGMA1} N*s/m, viscous_friction: {SIGMA2} N*s/m}}
  drive: {{type: motion_source, velocity: {velocity}}}
connections:
  rod: [seal.mech, drive.mech]
outputs:
  F: {{signal: seal.force, unit: N}}
metrics: {{t_end: {t_end} s}}
"""
    path = tmp_path / "lugre.yaml"
    path.write_text(text)
    model, values = load_model(path)
    return simulate(model, t_end, values)


def g(v, f_s=F_S):
    return F_C + (f_s - F_C) * math.exp(-(v / V_S) ** 2)


@pytest.mark.parametrize("v", [0.002, 0.01, 0.05, -0.02])
def test_sliding_steadily_it_is_the_stribeck_law(tmp_path, v):
    sol = bench(tmp_path, f"{v} m/s")
    assert sol["F"][-1] == pytest.approx(-(math.copysign(g(abs(v)), v) + SIGMA2 * v), rel=1e-4)


def test_from_rest_the_bristles_deflect_as_a_spring(tmp_path):
    """v = 20 µm/s for 0.5 s: x = 10 µm, a tenth of g/σ0 = 100 µm; F = σ0 z + σ1 dz/dt + σ2 v with
    z, dz/dt from the closed form at constant v (g(v) = F_s here: v ≪ v_s)."""
    v = 2e-5
    sol = bench(tmp_path, f"{v} m/s")
    gv = g(v)
    for t in (0.1, 0.25, 0.5):
        x = v * t
        z = gv / SIGMA0 * (1 - math.exp(-SIGMA0 * x / gv))
        dz = v * (1 - SIGMA0 * z / gv)
        f = float(np.interp(t, sol.t, sol["F"]))
        assert f == pytest.approx(-(SIGMA0 * z + SIGMA1 * dz + SIGMA2 * v), rel=1e-3)
    assert -sol["F"][-1] == pytest.approx(SIGMA0 * v * 0.5, rel=0.06)   # nearly the spring σ0·x


def test_with_no_stribeck_peak_it_is_coulomb_friction(tmp_path):
    for v in (0.001, 0.03):
        sol = bench(tmp_path, f"{v} m/s", f_s=F_C, t_end=2.0)   # settled: x ≫ g/σ0
        assert sol["F"][-1] == pytest.approx(-(F_C + SIGMA2 * v), rel=1e-4)


def test_a_static_force_below_the_coulomb_level_is_refused(tmp_path):
    from hydrolib.errors import HydroError
    with pytest.raises(HydroError, match="below the Coulomb level"):
        bench(tmp_path, "0.01 m/s", f_s=30.0)
