"""How the solver's cost grows with the circuit (issue 26): a line of N orifice + volume segments
and n cranes in one circuit, each case in its own process with an empty compile cache.

Run:  python bench/bench_scale.py            (the table; about 3 minutes on 2 cores)
      python bench/bench_scale.py --crossover (dense inverse, indexed sparse L U and straight-line
                                               L U at 5 ... 300 states)

Columns: states, steps, rhs calls, solver wall time per step and per simulated second (median of
7 runs), the compile time (translation and cc, or numba), and the process's peak memory. Public
tools only: time.perf_counter and resource.getrusage.
"""
from __future__ import annotations

import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))


def line_yaml(n: int) -> str:
    """A supply, n segments (an orifice of 20 l/min at 1 bar and a 0.05 l volume each), a
    throttle of 5 l/min at 50 bar to tank: the chain a hose's wave model makes, N pressure states."""
    comps = ["  supply: {type: supply, pressure: 100 bar}", "  tank: {type: tank}",
             "  throttle: {type: orifice, nominal_flow: 5 l/min, nominal_pressure_drop: 50 bar}"]
    nets = ["  n_in: [supply.p, r0.a]", "  n_out: [throttle.b, tank.t]"]
    for i in range(n):
        comps += [f"  r{i}: {{type: orifice, nominal_flow: 20 l/min, nominal_pressure_drop: 1 bar}}",
                  f"  v{i}: {{type: volume, volume: 0.05 l}}"]
        nets.append(f"  n{i}: [r{i}.b, v{i}.a, {f'r{i + 1}.a' if i + 1 < n else 'throttle.a'}]")
    return "\n".join(["name: line", "fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}",
                      "components:", *comps, "connections:", *nets, "metrics: {t_end: 1 s}", ""])


def hose_yaml(n: int) -> str:
    """A 20 m hose of n segments (2n states: the wave model) from a supply into a throttle to tank."""
    return f"""name: hose
fluid: {{bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}}
components:
  supply: {{type: supply, pressure: 100 bar}}
  tank: {{type: tank}}
  hose: {{type: transmission_line, length: 20 m, inner_diameter: 12 mm, segments: {n}}}
  throttle: {{type: orifice, nominal_flow: 20 l/min, nominal_pressure_drop: 50 bar}}
connections:
  a: [supply.p, hose.a]
  b: [hose.b, throttle.a]
  out: [throttle.b, tank.t]
metrics: {{t_end: 1 s}}
"""


def case(kind: str, n: int, sparse_min: int | None, straight_max: int | None = None) -> dict:
    """One row, measured in this process."""
    from hydrolib.compile import sparsity
    from hydrolib.read.circuit import loads_circuit
    from hydrolib.compile.compiler import compile_circuit
    from hydrolib.solve.simulate import simulate
    if sparse_min is not None:
        sparsity.SPARSE_MIN = sparse_min
    if straight_max is not None:
        sparsity.STRAIGHT_LU_MAX = straight_max
    if kind == "line":
        text, t_end = line_yaml(n), 1.0
    elif kind == "hose":
        text, t_end = hose_yaml(n), 1.0
    else:
        from bench_crane import multi_crane
        text, t_end = multi_crane(n), 25.0
    t0 = time.perf_counter()
    model = compile_circuit(loads_circuit(text, f"{kind}{n}.yaml"))
    simulate(model, t_end=1e-3)   # translation, cc (or numba) and load
    compile_s = time.perf_counter() - t0
    walls = []
    for _ in range(7):   # only the stats kept: the peak memory is one run's
        st = simulate(model, t_end=t_end).stats
        walls.append(st["wall_s"])
    wall = statistics.median(walls)
    fastest = min(walls)   # the least disturbed run, for the ratios below
    return {"case": f"{kind} {n}", "states": model.n_states, "steps": st["steps"], "rhs": st["rhs_evals"],
            "per_step_ms": 1e3 * wall / st["steps"], "per_second_s": wall / t_end, "compile_s": compile_s,
            "fastest_s": fastest,
            "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, "method": st["method"]}


def run(kind: str, n: int, sparse_min: int | None = None, straight_max: int | None = None) -> dict:
    env = {**os.environ, "HYDRO_CACHE_DIR": tempfile.mkdtemp(prefix="hydro_scale_")}
    args = [sys.executable, __file__, "--case", kind, str(n), "" if sparse_min is None else str(sparse_min),
            "" if straight_max is None else str(straight_max)]
    out = subprocess.run(args, env=env, capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def table(rows: list[dict]) -> None:
    print(f"  {'case':10s} {'states':>6s} {'steps':>6s} {'rhs':>6s} {'ms/step':>9s} {'s per 1 s':>10s} "
          f"{'compile s':>9s} {'peak MB':>8s}")
    for r in rows:
        print(f"  {r['case']:10s} {r['states']:6d} {r['steps']:6d} {r['rhs']:6d} {r['per_step_ms']:9.4f} "
              f"{r['per_second_s']:10.4f} {r['compile_s']:9.1f} {r['peak_mb']:8.0f}", flush=True)


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--case":
        opt = [int(a) if a else None for a in sys.argv[4:6]]
        print(json.dumps(case(sys.argv[2], int(sys.argv[3]), *opt)))
        return
    if len(sys.argv) > 1 and sys.argv[1] == "--crossover":
        print("ms per step, line of N segments: the dense inverse, the indexed sparse L U, the straight-line L U")
        print(f"  {'N':>5s} {'dense':>9s} {'indexed':>9s} {'straight':>9s}")
        for n in (5, 10, 15, 20, 30, 50, 100, 300):
            d, s, g = run("line", n, 10 ** 6, 0), run("line", n, 0, 0), run("line", n, 10 ** 6, 10 ** 6)
            print(f"  {n:5d} {d['per_step_ms']:9.4f} {s['per_step_ms']:9.4f} {g['per_step_ms']:9.4f}", flush=True)
        return
    print("a line of N segments, 1 s simulated:")
    lines = [run("line", n) for n in (10, 20, 50, 200, 1000)]
    table(lines)
    by = {r["case"]: r for r in lines}
    print(f"  cost per step, 200 against 20 segments: {by['line 200']['per_step_ms'] / by['line 20']['per_step_ms']:.1f} "
          f"(linear: 10); the 1000-segment line's 1 s: {by['line 1000']['per_second_s']:.2f} s of solver time")
    print("\na 20 m hose as one transmission_line of N segments (2N states), 1 s simulated:")
    table([run("hose", n) for n in (10, 100, 500)])
    print("\nn cranes in one circuit, the 25 s cycle at psi = 3:")
    cranes = [run("cranes", n) for n in (1, 3, 10)]
    table(cranes)
    one, ten = cranes[0]["per_second_s"], cranes[-1]["per_second_s"]
    print(f"  10 cranes against 1: {ten / one:.1f} times the solver time (linear: 10)")
    # this VM's speed drifts by up to 2x between minutes: the goals' ratios again, as interleaved pairs
    # (each case's fastest of its 7 runs: on a shared VM the least disturbed is the cost)
    pairs = {"line 200 / line 20, per step": [], "10 cranes / 1 crane, solver time": []}
    for _ in range(3):
        a, b = run("line", 20), run("line", 200)
        pairs["line 200 / line 20, per step"].append((b["fastest_s"] / b["steps"]) / (a["fastest_s"] / a["steps"]))
        a, b = run("cranes", 1), run("cranes", 10)
        pairs["10 cranes / 1 crane, solver time"].append(b["fastest_s"] / a["fastest_s"])
    print("\ninterleaved pairs, each case in its own process, its fastest of 7 runs (median and range of 3):")
    for name, r in pairs.items():
        print(f"  {name}: {statistics.median(r):.1f} ({min(r):.1f}-{max(r):.1f})")


if __name__ == "__main__":
    main()
