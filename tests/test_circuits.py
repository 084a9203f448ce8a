"""Level 2-3: circuits against analytic answers, invariants and the paper's behaviour."""
import math

import numpy as np
import pytest

from hydrolib.analyses.metrics import solution_metrics
from hydrolib.solve.simulate import SolverOptions, simulate, initial_state, input_table

from .conftest import model_of


def test_closed_volume_charges_at_beta_q_over_v():
    sol = simulate(model_of("volume_charge"))
    beta, q, v = 1e9, 6 / 60000, 1e-3
    np.testing.assert_allclose(sol["p"], beta * q / v * sol.t, rtol=1e-6, atol=10)


def test_orifice_charges_volume_to_supply():
    sol = simulate(model_of("orifice_volume"))
    cv = 10 / 60000 / math.sqrt(10e5)
    # exact solution of dp/dt = c sqrt(pS - p), c = β Cv / V: sqrt(pS - p) = sqrt(pS) - c t / 2
    c = 1e9 / 2e-3 * cv
    for k in (1, 2):  # 1 and 2 ms, while p_S - p >> Δp_t
        expect = 100e5 - (math.sqrt(100e5) - c * sol.t[k] / 2) ** 2
        assert sol["p"][k] == pytest.approx(expect, rel=3e-3)
    assert sol["p"][-1] == pytest.approx(100e5, rel=1e-4)


def test_cylinder_steady_speed_is_q_over_a():
    model = model_of("cylinder_lift")
    sol = simulate(model)
    a_p = math.pi / 4 * 0.063 ** 2
    v = np.gradient(sol["s"], sol.t)
    assert v[-200:].mean() == pytest.approx(20 / 60000 / a_p, rel=1e-3)
    # the pressure settles at the load pressure plus the viscous force, (m g + b v) / A_p
    assert sol["p"][-1] == pytest.approx((1000 * 9.81 + 2e4 * v[-1]) / a_p, rel=1e-3)


def _natural_frequency(beta):
    """ω [rad/s] from the half periods of the speed ripple, and the analytic value at mid-window."""
    model = model_of("cylinder_lift")
    sol = simulate(model, theta=model.theta({"fluid.bulk_modulus": beta}))
    a_p = math.pi / 4 * 0.063 ** 2
    win = slice(20, 300)
    v = np.gradient(sol["s"], sol.t)[win] - 20 / 60000 / a_p
    crossings = np.nonzero(np.diff(np.sign(v)) != 0)[0]
    measured = math.pi / np.mean(np.diff(crossings) / 1000.0)
    v1 = 0.2e-3 + a_p * sol["s"][win].mean()
    return measured, math.sqrt(beta * a_p ** 2 / (v1 * 1000.0))


def test_stiffer_oil_raises_natural_frequency():
    (w1, w1_exact), (w2, w2_exact) = _natural_frequency(1e9), _natural_frequency(2e9)
    assert w2 / w1 == pytest.approx(math.sqrt(2), rel=0.05)
    assert w1 == pytest.approx(w1_exact, rel=0.05)
    assert w2 == pytest.approx(w2_exact, rel=0.05)


def test_plain_python_rhs_gives_identical_numbers(crane):
    th = crane.theta({"psi": 3.0})
    tab = input_table(crane, th, None)
    fast, slow = crane.module(True), crane.module(False)
    y0 = initial_state(crane, th, tab, slow)
    rng = np.random.default_rng(1)
    n, nr = crane.n_states, len(crane.layout.records)
    for _ in range(20):
        y = y0 + rng.normal(size=n) * np.array(crane.layout.typical) * 0.1
        t = rng.uniform(0, 25)
        d1, d2, r1, r2 = np.zeros(n), np.zeros(n), np.zeros(nr), np.zeros(nr)
        fast.rhs(t, y, th, tab, d1, r1)
        slow.rhs(t, y, th, tab, d2, r2)
        assert np.array_equal(d1, d2) and np.array_equal(r1, r2)
        d3 = np.zeros(n)
        fast.deriv(t, y, th, tab, d3)  # the integrator's copy without the records
        assert np.array_equal(d1, d3)


def test_plain_python_integration_is_bit_identical(crane):
    """The debugging path is the compiled one, step for step: same calls, same numbers."""
    vals = {"psi": 1.5, "cv_bt": 0.85e-6}
    fast = simulate(crane, values=vals)
    slow = simulate(crane, values=vals, options=SolverOptions(compiled=False))
    assert fast.stats["rhs_evals"] == slow.stats["rhs_evals"]
    assert np.array_equal(fast.y, slow.y) and np.array_equal(fast.rec, slow.rec)


def test_crane_holds_at_rest_before_lifting(crane_runs):
    sol = crane_runs["psi3"]
    k = int(0.9 * 1000)
    assert abs(sol["s"][k]) < 1e-5
    a_p = math.pi / 4 * 0.125 ** 2
    assert sol["p2"][0] == pytest.approx(162.65e3 / a_p, rel=1e-3)  # static load / A_p at s = 0


@pytest.mark.parametrize("case", ["psi1.5", "psi3"])
def test_line_volume_balance_over_the_whole_run(crane_runs, case):
    """∫ (Q_in - Q_out) dt of the line over the whole cycle equals its stored oil change V/β Δp1 (eq. 7)."""
    sol = crane_runs[case]
    net = sol["cbv.flow"] - sol["cbv.check_flow"] + sol["dcv.flow_pa"] - sol["dcv.flow_at"]
    stored = 1.5e-3 / 1e9 * (sol["p1"][-1] - sol["p1"][0])
    through = np.trapezoid(np.abs(sol["dcv.flow_pa"]) + np.abs(sol["dcv.flow_at"]), sol.t)
    assert np.trapezoid(net, sol.t) == pytest.approx(stored, abs=1e-4 * through)


def test_piston_side_volume_balance(crane_runs):
    """Piston side, volume growing with s: ∫ΣQ dt = ∫ V1/β dp2 (flows in include -A_p v)."""
    sol = crane_runs["psi1.5"]
    a_p = math.pi / 4 * 0.125 ** 2
    net = sol["cbv.check_flow"] - sol["cbv.flow"] - a_p * sol["rod.v"]
    v1 = 0.5e-3 + a_p * sol["s"]
    stored = np.trapezoid(v1 / 1e9 * np.gradient(sol["p2"], sol.t), sol.t)
    through = np.trapezoid(np.abs(a_p * sol["rod.v"]), sol.t)
    assert np.trapezoid(net, sol.t) == pytest.approx(stored, abs=1e-4 * through)


def test_lifting_follows_and_lowering_lags(crane_runs):
    sol = crane_runs["psi3"]
    s_ref = sol["reference.position"]
    k = int(6 * 1000)
    assert abs(sol["s"][k] - s_ref[k]) < 0.05          # lifting follows the reference
    assert sol["s"][int(11.5 * 1000)] > 0.9
    assert sol["s"][int(24 * 1000)] > 0.1              # Fig. 11: the lowering lags (overlap)


def test_paper_oscillation_ordering(crane_runs):
    m = {k: solution_metrics(s) for k, s in crane_runs.items()}
    o3 = m["psi3"]["oscillation"]
    assert o3 > 1e4
    assert m["psi1"]["oscillation"] < 0.3 * o3           # Fig. 13: ψ = 1 clearly calmer
    assert m["dcv"]["oscillation"] < 0.03 * o3           # DCV throttling: little oscillation
    assert crane_runs["psi3"]["p3"].min() < 0            # Fig. 12: p3 swings through zero


def test_higher_pilot_ratio_lowers_with_lower_p3(crane_runs):
    m1, m5 = solution_metrics(crane_runs["psi1"]), solution_metrics(crane_runs["psi5"])
    assert m5["p3_ss_max"] < m1["p3_ss_max"]


def test_accuracy_against_tight_tolerance(crane):
    vals = {"psi": 1.5, "cv_bt": 0.85e-6}
    ref = simulate(crane, values=vals, options=SolverOptions(rtol=1e-9, h_max=0.005))
    run = simulate(crane, values=vals)
    assert np.abs(run["p2"] - ref["p2"]).max() < 0.1e5


def test_solver_failure_names_time_and_states(crane):
    from hydrolib.errors import SolverError
    with pytest.raises(SolverError, match=r"solver failed at t = .* s: .*states: .*="):
        simulate(crane, t_end=3.0, options=SolverOptions(max_steps=50))


def test_prescribed_motion_force_is_eq8_9():
    sol = simulate(model_of("friction_bench"))
    f_h = 10e5 * math.pi / 4 * 0.05 ** 2
    assert sol["F"][-1] == pytest.approx(f_h - (100 + 0.02 * f_h), rel=1e-9)


def test_data_driven_command_reproduces_the_controller(crane, crane_runs):
    """u_ref from a data column drives the DCV exactly as the controller did."""
    run = crane_runs["psi1.5"]
    replay = simulate(crane, values={"psi": 1.5, "cv_bt": 0.85e-6}, data={"u_ref": (run.t, run["u_ref"])})
    assert np.abs(replay["p2"] - run["p2"]).max() < 0.5e5
    assert np.abs(replay["s"] - run["s"]).max() < 1e-3


def test_batch_on_all_cores_gives_the_single_runs_numbers(crane):
    """simulate_batch (numba prange, strided lanes) is the same integrator: identical results."""
    from hydrolib.solve.simulate import simulate, simulate_batch
    designs = [{"psi": 1.0}, {"psi": 3.0}, {"psi": 5.0, "cv_bt": 0.7e-6}]
    for one, many in zip((simulate(crane, values=d) for d in designs), simulate_batch(crane, designs)):
        assert np.array_equal(one["p2"], many["p2"]) and np.array_equal(one.rec, many.rec)
