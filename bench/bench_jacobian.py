"""The Jacobian's cost as a machine grows: n functions on one load-sensing pump (2, 4, 8), each a
flow-sharing section and a cylinder with its own load, all commanded together. The shared pump
line and LS line couple every section, so a coloured difference Jacobian needs more colours (rhs
calls) as sections are added; the generated one (hydrolib/compile/forward.py) costs its nonzeros.

Each machine runs both ways in one process (HYDRO_JACOBIAN=differences compiles the other
library): rhs calls per step (accepted and rejected, median), µs per step (the fastest of 21
runs, and their median).

Run:  python bench/bench_jacobian.py       (public tools only: time.perf_counter)
"""
from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hydrolib.api import load_model
from hydrolib.solve.simulate import simulate, solver_options
from tests.machines import machine_yaml


def measure(path: Path, jacobian: str, repeats: int = 21) -> dict:
    os.environ["HYDRO_JACOBIAN"] = jacobian
    model, values = load_model(str(path), {})
    opt = solver_options(model)
    simulate(model, 5.5, values, options=opt)           # compile or load, and warm up
    per_step, calls = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        sol = simulate(model, 5.5, values, options=opt)
        wall = time.perf_counter() - t0
        st = sol.stats
        steps = st["steps"] + st["rejected"]
        per_step.append(st["wall_s"] / steps * 1e6)
        calls.append(st["rhs_evals"] / steps)
        del wall
    # the fastest of the repeats: a run is 3-30 ms, where a shared machine's noise is of that size
    return {"states": model.n_states, "calls": statistics.median(calls), "us": min(per_step),
            "median_us": statistics.median(per_step), "steps": steps}


def main() -> None:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in (2, 4, 8):
            path = Path(tmp) / f"machine_{n}.yaml"
            path.write_text(machine_yaml(n))
            for how in ("differences", "exact"):
                rows.append((n, how, measure(path, how)))
    os.environ.pop("HYDRO_JACOBIAN", None)
    print(f"{'functions':>9} {'states':>6} {'Jacobian':>12} {'steps':>6} {'rhs calls/step':>15} {'µs/step':>8} "
          f"{'(median)':>8}")
    for n, how, r in rows:
        print(f"{n:>9} {r['states']:>6} {how:>12} {r['steps']:>6} {r['calls']:>15.1f} {r['us']:>8.1f} "
              f"{r['median_us']:>8.1f}")
    for how in ("differences", "exact"):
        c = {n: r for n, h, r in rows if h == how}
        print(f"{how}: rhs calls a step 2/4/8 = {c[2]['calls']:.1f}/{c[4]['calls']:.1f}/{c[8]['calls']:.1f}; "
              f"cost a step of 8 functions / 2 = {c[8]['us'] / c[2]['us']:.2f} (goal for exact <= 3.5)")


if __name__ == "__main__":
    main()
