"""What each backend of the one integrator text (solve/rodas.py) buys (issue 25): the C library
(the text translated, compiled by cc), numba (the text compiled by numba: the fast path where there
is no C compiler) and plain Python (the text run as written: a debugger's breakpoint in a step).

Each backend runs in a process of its own with an empty cache: the first simulation (translation
and compile, or numba's compile, and the run) and then the median of 5 crane cycles (ψ = 3, 25 s;
the plain-Python one once: it takes about 20 s). The numbers must
agree to the last bit between backends (tests/test_csolver.py); here the rhs calls are printed
beside the times to show it. Public tools only: time.perf_counter in a subprocess.

Run:  python bench/bench_backends.py
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CASE = r"""
import json, statistics, sys, time, warnings
warnings.simplefilter("ignore")
sys.path.insert(0, sys.argv[1])
t0 = time.perf_counter()
from hydrolib.api import load_model
from hydrolib.solve.simulate import SolverOptions, default_t_end, simulate
model, values = load_model(sys.argv[1] + "/circuits/crane.yaml")
values = {**values, "psi": 3.0}
plain = sys.argv[2] == "python"
opt = SolverOptions(compiled=not plain)
t_end = default_t_end(model)
first = simulate(model, t_end, values, options=opt)
t_first = time.perf_counter() - t0
walls = []
for _ in range(1 if plain else 5):
    t1 = time.perf_counter()
    sol = simulate(model, t_end, values, options=opt)
    walls.append(time.perf_counter() - t1)
print(json.dumps({"method": sol.stats["method"], "t_end": t_end, "first_s": t_first,
                  "run_ms": 1e3 * statistics.median(walls), "rhs": sol.stats["rhs_evals"]}))
"""


def run(backend: str) -> dict:
    env = {**os.environ, "HYDRO_CACHE_DIR": tempfile.mkdtemp(prefix="hydro_backend_")}
    if backend == "numba":
        env["HYDRO_BACKEND"] = "numba"
    out = subprocess.run([sys.executable, "-c", CASE, str(ROOT), backend], env=env, capture_output=True,
                         text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    print(f"  {'backend':14s} {'method':18s} {'simulated':>9s} {'first run s':>11s} {'run ms':>9s} {'rhs':>7s}")
    for backend in ("c", "numba", "python"):
        r = run(backend)
        print(f"  {backend:14s} {r['method']:18s} {r['t_end']:7.1f} s {r['first_s']:11.1f} {r['run_ms']:9.1f} "
              f"{r['rhs']:7d}", flush=True)


if __name__ == "__main__":
    main()
