"""Level 1: each kernel against an analytic answer (paper eq. 4, 12, 13, 17-19, 3)."""
import math

import numpy as np
import pytest

from hydrolib.components.valve43 import (compensated_pressure, edge_drops, overlap_openings, overlap_table,
                                         spool_acceleration, table_openings)
from hydrolib.components.fluid import effective_bulk_modulus
from hydrolib.components.mechanics import boom_angle, boom_kinematics, static_force
from hydrolib.components.restrictors import orifice_flow
from hydrolib.components.signals import lift_pause_lower
from hydrolib.components.valves import cbv_flow, check_valve_flow
from hydrolib.smooth_laws import follow_band, metered_flow, pwl, signed_sqrt, table_bracket, table_lerp
from hydrolib.solve.simulate import lookup_row

CV, DPT = 2e-6, 0.2e5


def test_orifice_law_turbulent_and_laminar():
    # far above the laminar region Q = Cv sqrt(dp) (eq. 4); antisymmetric; linear through zero
    dp = 50e5
    assert orifice_flow(dp, 0.0, CV, DPT) == pytest.approx(CV * math.sqrt(dp), rel=1e-5)
    assert orifice_flow(0.0, dp, CV, DPT) == pytest.approx(-CV * math.sqrt(dp), rel=1e-5)
    slope = orifice_flow(1.0, 0.0, CV, DPT)
    assert slope == pytest.approx(CV / math.sqrt(DPT), rel=1e-6)  # finite conductance at dp = 0


def test_eq6_datasheet_point_gives_paper_cv():
    # 16 bar at 120 l/min fully open -> Cv = 1.58e-6 (section 3.4)
    assert 120 / 60000 / math.sqrt(16e5) == pytest.approx(1.58e-6, rel=0.005)


def test_check_valve_cracks_and_opens_over_spring():
    p_cr, k_s = 2e5, 1e5
    assert check_valve_flow(1.9e5, 0.0, p_cr, k_s, CV, DPT) == 0.0
    half = check_valve_flow(2.5e5, 0.0, p_cr, k_s, CV, DPT)
    full = check_valve_flow(3.0e5, 0.0, p_cr, k_s, CV, DPT)
    assert half == pytest.approx(0.5 * CV * signed_sqrt(2.5e5, DPT))
    assert full == pytest.approx(CV * signed_sqrt(3e5, DPT))
    assert check_valve_flow(0.0, 10e5, p_cr, k_s, CV, DPT) == 0.0  # no reverse flow


def _cbv(p2, p1, p3, ff=0.0, gain=0.0):
    return cbv_flow(p2, p1, p3, 3.0, 235e5, 300e5, 1.58e-6, DPT, ff, gain, 0.0, 1e5, 0.005, 0.0)


def test_cbv_opens_at_pilot_balance():
    # eq. 13: ξ = 0 while p2 + ψ p3 ≤ p_cr, then linear in (p2 + ψ p3 - p_cr)/k_s
    p3 = 20e5
    p2_crack = 235e5 - 3.0 * p3
    assert _cbv(p2_crack - 1e3, 0.0, p3)[1] == 0.0
    assert _cbv(p2_crack + 150e5, 0.0, p3)[1] == pytest.approx(0.5)
    assert _cbv(p2_crack + 400e5, 0.0, p3)[1] == 1.0
    q, xi, _ = _cbv(p2_crack + 150e5, 10e5, p3)
    assert q == pytest.approx(0.5 * 1.58e-6 * signed_sqrt(p2_crack + 140e5, DPT))


def test_cbv_flow_force_closes():
    base = _cbv(200e5, 10e5, 30e5)[1]
    with_ff = _cbv(200e5, 10e5, 30e5, 1.0, 0.5)[1]
    assert 0 < with_ff < base
    assert with_ff == pytest.approx((200e5 + 90e5 - 235e5) / (300e5 + 0.5 * 190e5))


def test_hysteresis_band():
    assert follow_band(0.5, 0.45, 0.2) == 0.45        # inside the band: held
    assert follow_band(0.8, 0.45, 0.2) == pytest.approx(0.7)


def table(xs, ys, a=2):
    """(vector, offset, size) as the compiler passes a table: here behind a few other parameters."""
    return np.concatenate([np.full(a, np.nan), xs, ys, [np.nan]]), a, len(xs)


def test_reference_edges_and_pwl():
    tab = table([-0.02, 0.10, 1.0], [0.0, 0.03, 1.0])
    assert pwl(0.0, *tab) == pytest.approx(0.005)   # 0.5 % open at neutral (reference page)
    assert pwl(-0.5, *tab) == 0.0 and pwl(2.0, *tab) == 1.0
    tab = table(*overlap_table("PA", 0.1))          # ISO: P→A opens for y > 0
    assert pwl(0.1, *tab) == 0.0 and pwl(0.55, *tab) == pytest.approx(0.5)
    tab = table(*overlap_table("PB", 0.1))
    assert pwl(-0.55, *tab) == pytest.approx(0.5) and pwl(0.3, *tab) == 0.0


def test_table_lookup_is_np_interp():
    rng = np.random.default_rng(2)
    t = np.cumsum(rng.uniform(0.001, 0.1, 50))
    for index in (lookup_row(t), np.zeros(50), np.full(50, 48.0), rng.integers(-5, 60, 50).astype(float)):
        # the lookup index only says where to start looking: a stale or wrong one gives the same values
        tab = np.vstack([t, index, rng.normal(size=50), rng.normal(size=50)])
        for x in np.concatenate([rng.uniform(t[0] - 1, t[-1] + 1, 200), t]):
            lo, w = table_bracket(x, tab)
            assert table_lerp(tab, 3, lo, w) == pytest.approx(np.interp(x, t, tab[3]), rel=1e-12, abs=1e-12)


def test_table_lookup_walks_a_sample_or_two():
    # on uneven samples with gaps (as the seal data), the index leaves at most a few steps to walk
    rng = np.random.default_rng(3)
    t = np.cumsum(np.where(rng.random(5000) < 0.01, 0.265, rng.choice([0.010, 0.011], 5000)))
    index, n = lookup_row(t), t.size
    x = rng.uniform(t[0], t[-1], 2000)
    cell = np.minimum(((x - t[0]) / (t[-1] - t[0]) * n).astype(int), n - 1)
    walk = np.searchsorted(t, x, side="right") - 1 - index[cell]
    assert walk.min() >= 0 and walk.max() <= 2


def test_compensator_cases_eq18_19():
    # normal: p_LS + p0; saturated: p_S; load above supply: p_LS (no reverse flow). ISO: y > 0 feeds A
    assert compensated_pressure(0.5, 210e5, 100e5, 0.0, 7e5) == (107e5, 100e5)
    assert compensated_pressure(0.5, 210e5, 205e5, 0.0, 7e5)[0] == 210e5
    assert compensated_pressure(0.5, 210e5, 220e5, 0.0, 7e5)[0] == 220e5
    assert compensated_pressure(-0.5, 210e5, 0.0, 50e5, 7e5)[1] == 50e5   # LS = B's when y < 0
    assert compensated_pressure(0.0, 210e5, 50e5, 80e5, 7e5)[1] == 0.0


def test_the_three_compensators_drops_across_the_inlet_edges():
    """none: the supply's drop; inlet: p0 across the fed edge whatever the load (eq. 18), nothing
    back from a load above the supply; flow sharing: p_P - max(p_port, p_LS), never negative."""
    assert edge_drops(0.5, 200e5, 50e5, 10e5, 0.0, 7e5, 0.0)[:2] == (150e5, 190e5)
    assert edge_drops(0.5, 200e5, 50e5, 10e5, 1.0, 7e5, 0.0)[0] == pytest.approx(7e5)
    assert edge_drops(-0.5, 200e5, 50e5, 10e5, 1.0, 7e5, 0.0)[1] == pytest.approx(7e5)
    assert edge_drops(0.5, 200e5, 220e5, 10e5, 1.0, 7e5, 0.0)[0] == 0.0
    assert edge_drops(0.5, 200e5, 50e5, 10e5, 2.0, 7e5, 120e5)[:2] == (80e5, 80e5)
    assert edge_drops(0.5, 100e5, 50e5, 10e5, 2.0, 7e5, 120e5)[:2] == (0.0, 0.0)


def test_tables_of_linear_edges_equal_the_overlap_law():
    """`edges:` written as {overlap: o} and no edges at all (linear past `overlap`) open alike."""
    n = 2
    v = np.concatenate([np.concatenate(overlap_table(e, 0.1)) for e in ("PA", "PB", "AT", "BT")])
    for y in np.linspace(-1, 1, 41):
        assert table_openings(y, v, 0, 2 * n, 4 * n, 6 * n, n, 0.0, 0.0) == pytest.approx(overlap_openings(y, 0.1),
                                                                                         abs=1e-15)


def test_compensated_flow_is_load_independent():
    xi = overlap_openings(0.55, 0.1)[0]
    q1 = metered_flow(xi, CV, edge_drops(0.55, 210e5, 50e5, 0.0, 1.0, 7e5, 0.0)[0], DPT)
    q2 = metered_flow(xi, CV, edge_drops(0.55, 210e5, 150e5, 0.0, 1.0, 7e5, 0.0)[0], DPT)
    assert q1 == pytest.approx(q2) == pytest.approx(0.5 * CV * signed_sqrt(7e5, DPT))


def test_spool_static_gain_and_clip():
    assert spool_acceleration(0.3, 0.3, 0.0, 30.0, 0.8) == 0.0
    assert spool_acceleration(5.0, 1.0, 0.0, 30.0, 0.8) == 0.0  # command clipped to 1


def test_trapezoid_lifts_the_stroke_and_returns():
    v, s = lift_pause_lower(11.0, 1.0, 10.0, 1.5, 2.0, 1.0, 0.0)
    assert (v, s) == (0.0, pytest.approx(1.0))
    assert lift_pause_lower(6.0, 1.0, 10.0, 1.5, 2.0, 1.0, 0.0)[0] == pytest.approx(1.0 / 8.5)  # eq. 3
    assert lift_pause_lower(18.0, 1.0, 10.0, 1.5, 2.0, 1.0, 0.0)[0] == pytest.approx(-1.0 / 8.5)
    assert lift_pause_lower(24.0, 1.0, 10.0, 1.5, 2.0, 1.0, 0.0)[1] == pytest.approx(0.0, abs=1e-12)


GEOM = dict(base_x=0.7, base_y=-0.98, rod_eye_distance=2.0, min_length=1.536, mass=5000.0,
            gravity=9.81, cog_distance=4.0)


def test_boom_geometry_reference_page():
    # θ = -4.4° … 47.3° over the stroke, r = 1.20 … 0.93 m
    th0, th1 = boom_angle(0.0, GEOM.get), boom_angle(1.0, GEOM.get)
    assert math.degrees(th0) == pytest.approx(-4.4, abs=0.05)
    assert math.degrees(th1) == pytest.approx(47.3, abs=0.05)
    r0 = boom_kinematics(th0, 0.7, -0.98, 2.0, 1.536)[1]
    r1 = boom_kinematics(th1, 0.7, -0.98, 2.0, 1.536)[1]
    assert (r0, r1) == (pytest.approx(1.20, abs=0.005), pytest.approx(0.93, abs=0.005))
    # r = dl/dθ: compare with a central difference of l
    h = 1e-6
    dl = (boom_kinematics(0.3 + h, 0.7, -0.98, 2.0, 1.536)[0] - boom_kinematics(0.3 - h, 0.7, -0.98, 2.0, 1.536)[0]) / (2 * h)
    assert boom_kinematics(0.3, 0.7, -0.98, 2.0, 1.536)[1] == pytest.approx(dl, rel=1e-7)


def test_static_force_checkpoints():
    # reference page: 163.3 kN … 143.1 kN; 163.3 kN is the maximum over the stroke (near s = 0.26 m)
    forces = [static_force(s, GEOM.get) for s in np.linspace(0, 1, 201)]
    assert max(forces) == pytest.approx(163.3e3, rel=0.005)
    assert forces[-1] == pytest.approx(143.1e3, rel=0.005)


def test_entrained_air_softens_only_at_low_pressure():
    beta = 1e9
    assert effective_bulk_modulus(10e5, beta, 0.0, 0.01, 1.4, 0.0, -0.97e5, 0.2e5, 0.0, 0.01) == beta
    low = effective_bulk_modulus(1e5, beta, 1.0, 0.01, 1.4, 0.0, -0.97e5, 0.2e5, 0.0, 0.01)
    high = effective_bulk_modulus(200e5, beta, 1.0, 0.01, 1.4, 0.0, -0.97e5, 0.2e5, 0.0, 0.01)
    assert low < 0.2 * beta and high > 0.9 * beta


def test_a_batch_that_keeps_some_signals_gives_the_same_numbers_and_only_those():
    from hydrolib.solve.simulate import simulate_batch
    from .conftest import model_of
    model = model_of("meter_out")
    values = [{"cv": 2e-7}, {"cv": 3e-7}, {"cv": 4e-7}]
    full = simulate_batch(model, values, chunk=2)
    kept = simulate_batch(model, values, keep=["v", "p"], chunk=2)
    for f, k in zip(full, kept):
        assert np.array_equal(f["v"], k["v"]) and np.array_equal(f["p"], k["p"])
        assert sorted(k.names()) == sorted({model.spec.outputs["v"].ref, model.spec.outputs["p"].ref})
    with pytest.raises(KeyError, match="not kept"):
        kept[0]["s"]
