"""Optimisation: run time of the load-range search, and how reliably Complex and Complex-RF find the
optimum (against the 7 x 16 grid map), over many seeds; the loader crane's pump (one operating
case: 50 designs as declared, about 100 with --restarts 2; goal 100 designs in 5 s), medians of 3.

Run:  python bench/bench_optimize.py [--loader]   (public tools only: time.perf_counter, subprocess)
      --loader: the loader crane's times alone
"""
from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hydrolib.api import load_model  # noqa: E402
from hydrolib.analyses.optimize.evaluate import Evaluator  # noqa: E402
from hydrolib.analyses.optimize.problem import read_optimize_spec  # noqa: E402
from hydrolib.analyses.metrics import read_metrics  # noqa: E402
from hydrolib.analyses.optimize.study import grid_map, nominal_metrics, optimize  # noqa: E402


def whole_command(*args, circuit="crane.yaml", counts=None) -> float:
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "cli", "optimize", str(ROOT / "circuits" / circuit),
                        *args, "--out", out], check=True, capture_output=True, cwd=ROOT)
        wall = time.perf_counter() - t0
        if counts is not None:
            j = json.loads((Path(out) / "optimize.json").read_text())
            counts[:] = [j["evaluations"], j["simulations"]]
        return wall


def loader(runs=3):
    """The loader crane's pump: whole-process wall, median of `runs`, designs and simulations."""
    whole_command(circuit="loader_crane.yaml")   # compile / load the cache once
    for args in ([], ["--restarts", "2"]):
        counts = []
        w = statistics.median(whole_command(*args, circuit="loader_crane.yaml", counts=counts) for _ in range(runs))
        print(f"hydro optimize loader_crane.yaml {' '.join(args)}: {w:.2f} s wall, median of {runs} "
              f"({counts[0]} designs, {counts[1]} simulations)")


def reliability(seeds=20, min_load=3000.0):
    model, values = load_model(ROOT / "circuits" / "crane.yaml")
    ospec = read_optimize_spec(model.spec, read_metrics(model))
    ev = Evaluator(model, values, tuple(v.name for v in ospec.variables), ospec.load, None)
    o_nom = nominal_metrics(ev, ospec)
    print(f"\nreliability over {seeds} seeds (min load {min_load:.0f} kg): a hit beats all but <= 2 of the grid cells")
    print(f"  {'concept':9s} {'method':15s} {'hits':>6s} {'median evals':>13s} {'best e':>9s} {'worst e':>9s}")
    for concept in ("cbv+dcv", "dcv"):
        gm = grid_map(ev, concept, ospec, min_load, o_nom)
        for start, method, restarts in (("scan", "complex", 1), ("random", "complex", 1),
                                        ("random", "complex-rf", 1), ("random", "complex", 3)):
            es, evals = [], []
            for seed in range(seeds):
                opt = optimize(ev, concept, ospec.with_(restarts=restarts, start=start), min_load, o_nom, method,
                               seed=seed * restarts)  # disjoint seeds per run
                es.append(opt.e)
                evals.append(opt.evaluations)
            hits = sum(int((gm.e < e).sum()) <= 2 for e in es)
            label = ("default (scan)" if start == "scan" else method + (f" x{restarts}" if restarts > 1 else ""))
            print(f"  {concept:9s} {label:15s} {hits:3d}/{seeds} {sorted(evals)[seeds // 2]:13d} "
                  f"{min(es):9.4g} {max(es):9.4g}")


def main():
    loader()
    if "--loader" in sys.argv:
        return
    whole_command("--concept", "classical")  # compile / load the cache once
    for args in (["--concept", "dcv", "--search-load-range"], ["--concept", "cbv+dcv", "--search-load-range"],
                 ["--concept", "all", "--search-load-range", "--grid"]):
        print(f"hydro optimize crane.yaml {' '.join(args)}: {whole_command(*args):.1f} s wall (whole process)")
    reliability()


if __name__ == "__main__":
    main()
