"""Speed of one crane cycle: hydro's compiled path against scipy LSODA on the same circuit.

Run:  python bench/bench_crane.py        (prints a table; public tools only: time.perf_counter)
"""
from __future__ import annotations

import copy
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import yaml
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hydrolib.api import load_model  # noqa: E402
from hydrolib.read.circuit import loads_circuit  # noqa: E402
from hydrolib.compile.compiler import compile_circuit  # noqa: E402
from hydrolib.analyses.metrics import solution_metrics  # noqa: E402
from hydrolib.solve.simulate import Solution, SolverOptions, initial_state, input_table, simulate, simulate_batch  # noqa: E402

CASES = {"psi=3": {"psi": 3.0}, "psi=1.5, cv_bt=0.85e-6": {"psi": 1.5, "cv_bt": 0.85e-6}}


def median_wall(fn, runs=7):
    walls, out = [], None
    for _ in range(runs):
        out = fn()
        walls.append(out.stats["wall_s"])
    return statistics.median(walls), out


def scipy_lsoda(model, values, rtol=1e-6):
    """scipy solve_ivp(LSODA) driving the plain-Python rhs of the same compiled circuit."""
    mod = model.module(False)
    th = model.theta(values)
    tab = input_table(model, th, None)
    y0 = initial_state(model, th, tab, mod)
    n, rec = model.n_states, np.zeros(len(model.layout.records))
    calls = [0]

    def f(t, y):
        calls[0] += 1
        dy = np.empty(n)
        mod.rhs(t, y, th, tab, dy, rec)
        return dy

    t_out = np.linspace(0, 25, 25001)
    t0 = time.perf_counter()
    r = solve_ivp(f, (0, 25), y0, method="LSODA", t_eval=t_out, rtol=rtol, atol=np.array(model.layout.atol))
    wall = time.perf_counter() - t0
    recs = np.zeros((t_out.size, len(model.layout.records)))
    mod.observe(t_out, np.ascontiguousarray(r.y.T), th, tab, recs)
    sol = Solution(model, t_out, np.ascontiguousarray(r.y.T), recs, th)
    return wall, calls[0], r.y[1], solution_metrics(sol)


def row(name, wall, calls, p2, ref_p2, metrics, ref_metrics, base):
    dp2 = np.abs(p2 - ref_p2).max() / 1e5
    do = (metrics["oscillation"] / ref_metrics["oscillation"] - 1) * 100
    print(f"  {name:34s} {wall * 1e3:9.1f} {calls:9d} {dp2:9.3f} {do:+8.3f} {base / wall:8.1f}")


def multi_crane(n: int) -> str:
    """n independent cranes in one circuit (for how cost grows with circuit size)."""
    src = yaml.safe_load((ROOT / "circuits" / "crane.yaml").read_text())
    comps, conns, init = {}, {}, {}
    for k in range(n):
        ren = lambda s: f"c{k}_{s}"  # noqa: E731
        for name, body in src["components"].items():
            comps[ren(name)] = copy.deepcopy(body)   # shared objects would be dumped as YAML aliases
        for net, ports in src["connections"].items():
            conns[ren(net)] = [ren(p) for p in ports]
        init[ren("piston_side")] = "hold"
    return yaml.safe_dump({"name": f"cranes{n}", "fluid": src["fluid"], "parameters": src["parameters"],
                           "components": comps, "connections": conns, "initial": init, "metrics": src["metrics"]})


def main():
    model, _ = load_model(ROOT / "circuits" / "crane.yaml")
    t0 = time.perf_counter()
    simulate(model, t_end=0.01)
    print(f"compile or load from cache (this process): {time.perf_counter() - t0:.2f} s")
    print(f"\n  {'method':34s} {'wall ms':>9s} {'rhs':>9s} {'|Δp2| bar':>9s} {'ΔO %':>8s} {'× scipy':>8s}")
    for label, vals in CASES.items():
        ref = simulate(model, values=vals, options=SolverOptions(rtol=1e-9, h_max=0.005))
        mref = solution_metrics(ref)
        print(f"{label}  (reference: RODAS4 rtol 1e-9, {ref.stats['rhs_evals']} rhs calls)")
        w_sp, c_sp, p2_sp, m_sp = scipy_lsoda(model, vals)
        w_nb, s_nb = median_wall(lambda: simulate(model, values=vals))
        row(f"hydro {s_nb.stats['method']} (median of 7)", w_nb, s_nb.stats["rhs_evals"], s_nb["p2"], ref["p2"],
            solution_metrics(s_nb), mref, w_sp)
        if s_nb.stats["method"] == "RODAS4 (C)":   # the same integrator compiled by numba, for comparison
            numba_model, _ = load_model(ROOT / "circuits" / "crane.yaml")
            numba_model._modules["c"] = None
            w_n, s_n = median_wall(lambda: simulate(numba_model, values=vals))
            row(f"hydro {s_n.stats['method']} (median of 7)", w_n, s_n.stats["rhs_evals"], s_n["p2"], ref["p2"],
                solution_metrics(s_n), mref, w_sp)
        sweep = [simulate(model, values=vals, options=SolverOptions(rtol=SolverOptions().rtol * f))
                 for f in (0.9, 0.95, 1.05, 1.1)]
        worst_p2 = max(np.abs(s["p2"] - ref["p2"]).max() for s in [s_nb, *sweep]) / 1e5
        worst_o = max(abs(solution_metrics(s)["oscillation"] / mref["oscillation"] - 1) for s in [s_nb, *sweep])
        print(f"  {'  same, rtol within ±10 % (5 runs)':34s} {'':9s} {'':9s} {worst_p2:9.3f} {100 * worst_o:8.3f}"
              "   (worst: the error is sensitive to the step sequence)")
        s_py = simulate(model, values=vals, options=SolverOptions(compiled=False))
        row("hydro RODAS4, plain Python", s_py.stats["wall_s"], s_py.stats["rhs_evals"], s_py["p2"], ref["p2"],
            solution_metrics(s_py), mref, w_sp)
        row("scipy LSODA + plain-Python rhs", w_sp, c_sp, p2_sp, ref["p2"], m_sp, mref, w_sp)
    grid = [{"psi": p, "cv_bt": c} for p in (1, 1.5, 2, 2.5, 3, 4, 5) for c in np.linspace(0.5e-6, 2e-6, 16)]
    simulate_batch(model, grid[:2])  # compile / load the parallel batch
    t0 = time.perf_counter()
    sols = simulate_batch(model, grid)
    print(f"\nbatch 7 x 16 grid (psi x cv_bt), all cores: {time.perf_counter() - t0:.2f} s wall "
          f"for {len(grid)} runs ({sum(s is None for s in sols)} failed)")
    print("\ncost against simulated time (psi = 3):")
    for te in (25, 50, 100):
        w, s = median_wall(lambda: simulate(model, t_end=te), runs=3)
        print(f"  t_end = {te:4d} s: {w * 1e3:7.1f} ms, {s.stats['rhs_evals']} rhs calls")
    print("\ncost against circuit size (n cranes in one circuit, psi = 3):")
    for n in (1, 2, 3):
        m = compile_circuit(loads_circuit(multi_crane(n), f"cranes{n}.yaml")) if n > 1 else model
        simulate(m, t_end=0.01)
        w, s = median_wall(lambda: simulate(m), runs=3)
        print(f"  {n} crane(s), {m.n_states:2d} states: {w * 1e3:7.1f} ms, {s.stats['rhs_evals']} rhs calls")


if __name__ == "__main__":
    main()
