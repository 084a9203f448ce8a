"""hydro's RODAS4 against a hand-written all-numba explicit Dormand-Prince 5(4) (DOPRI5) on the same
compiled crane right-hand side, at the same accuracy: each solver's max |Δp2| against a tight RODAS4
reference (rtol 1e-9) over the ψ = 3 cycle, DOPRI5's tolerance tuned until its error matches
hydro's default. The peer is written here from the textbook (Hairer, Nørsett & Wanner, I, II.5):
the Dormand-Prince tableau, the standard step-size controller, and its 4th-order continuous
extension (the d-coefficients of Hairer's dopri5) for the 1 kHz output grid.

Run:  python bench/bench_dopri5.py        (public tools only: time.perf_counter)
"""
from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hydrolib.api import load_model  # noqa: E402
from hydrolib.solve.simulate import SolverOptions, _grid, initial_state, input_table, simulate  # noqa: E402

C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
A = np.array([[0, 0, 0, 0, 0, 0],
              [1 / 5, 0, 0, 0, 0, 0],
              [3 / 40, 9 / 40, 0, 0, 0, 0],
              [44 / 45, -56 / 15, 32 / 9, 0, 0, 0],
              [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0, 0],
              [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0],
              [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]])
B5 = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0])
B4 = np.array([5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40])
D = np.array([-12715105075 / 11282082432, 0, 87487479700 / 32700410799, -10690763975 / 1880347072,
              701980252875 / 199316789632, -1453857185 / 822651844, 69997945 / 29380423])


def make_dopri5(deriv):
    @numba.njit(cache=False)
    def dopri5(y0, th, tab, t_out, rtol, atol, h_max, y_out):
        n = y0.size
        k = np.zeros((7, n))
        y, ynew, tmp, err = y0.copy(), np.zeros(n), np.zeros(n), np.zeros(n)
        t, t_end, h = t_out[0], t_out[-1], 1e-6
        deriv(t, y, th, tab, k[0])
        j, steps = 0, 0
        y_out[0] = y
        j = 1
        while t < t_end and steps < 10_000_000:
            h = min(h, h_max, t_end - t)
            for s in range(1, 7):
                for i in range(n):
                    acc = 0.0
                    for r in range(s):
                        acc += A[s, r] * k[r, i]
                    tmp[i] = y[i] + h * acc
                deriv(t + C[s] * h, tmp, th, tab, k[s])
            for i in range(n):
                ynew[i] = tmp[i]            # stage 7 is the 5th-order solution (FSAL)
                e = 0.0
                for s in range(7):
                    e += (B5[s] - B4[s]) * k[s, i]
                err[i] = h * e / (atol[i] + rtol * max(abs(y[i]), abs(ynew[i])))
            en = np.sqrt(np.mean(err * err))
            steps += 1
            if en <= 1.0:
                t_new = t + h
                while j < t_out.size and t_out[j] <= t_new:
                    w = (t_out[j] - t) / h
                    for i in range(n):   # the continuous extension (Hairer's contd5)
                        r2 = ynew[i] - y[i]
                        r3 = h * k[0, i] - r2
                        r4 = r2 - h * k[6, i] - r3
                        r5 = 0.0
                        for s in range(7):
                            r5 += D[s] * k[s, i]
                        y_out[j, i] = y[i] + w * (r2 + (1 - w) * (r3 + w * (r4 + (1 - w) * h * r5)))
                    j += 1
                t, y[:] = t_new, ynew
                k[0] = k[6]
            h *= min(5.0, max(0.2, 0.9 * en ** -0.2)) if en > 0 else 5.0
        return steps
    return dopri5


def main():
    model, values = load_model(ROOT / "circuits" / "crane.yaml")
    mod = model.module(True)
    th = model.theta(values)
    tab = input_table(model, th, None)
    y0 = initial_state(model, th, tab, mod)
    t_out, atol, _ = _grid(model, 25.0, SolverOptions(), None)
    i_p2 = model.layout.state_index[model.spec.outputs["p2"].ref]
    ref = simulate(model, 25.0, values, options=SolverOptions(rtol=1e-9)).y[:, i_p2]

    walls, sol = [], None
    for _ in range(7):
        sol = simulate(model, 25.0, values)
        walls.append(sol.stats["wall_s"])
    rodas_wall, rodas_err = statistics.median(walls), np.abs(sol.y[:, i_p2] - ref).max() / 1e5
    print(f"RODAS4 (hydro, rtol 5e-6): {rodas_wall * 1e3:7.1f} ms, max |Δp2| {rodas_err:.4f} bar")

    dopri5 = make_dopri5(mod.deriv)
    y_out = np.zeros((t_out.size, model.n_states))
    dopri5(y0, th, tab, t_out[:3], 1e-3, atol, 0.05, y_out[:3])   # compile
    best = None
    for rtol in (1e-4, 1e-5, 1e-6, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9, 1e-10):
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            steps = dopri5(y0, th, tab, t_out, rtol, atol * (rtol / 5e-6), 0.05, y_out)   # atol scaled as rtol
            times.append(time.perf_counter() - t0)
        err = np.abs(y_out[:, i_p2] - ref).max() / 1e5
        wall = statistics.median(times)
        print(f"DOPRI5 rtol {rtol:7.0e}: {wall * 1e3:7.1f} ms, {steps} steps, max |Δp2| {err:.4f} bar")
        if err <= rodas_err and best is None:
            best = (rtol, wall, err)
    if best:
        # the ratio from interleaved pairs: this VM's speed drifts by up to 2x between minutes
        ratios = []
        for _ in range(15):
            w_ro = simulate(model, 25.0, values).stats["wall_s"]
            t0 = time.perf_counter()
            dopri5(y0, th, tab, t_out, best[0], atol * (best[0] / 5e-6), 0.05, y_out)
            ratios.append((time.perf_counter() - t0) / w_ro)
        print(f"at hydro's accuracy (DOPRI5 rtol {best[0]:.0e}): RODAS4 is {statistics.median(ratios):.2f} times "
              f"faster, median of 15 interleaved pairs ({min(ratios):.2f}-{max(ratios):.2f}; goal >= 1.5)")
    else:
        print("DOPRI5 did not reach hydro's accuracy at the tolerances tried")


if __name__ == "__main__":
    main()
