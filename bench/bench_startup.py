"""What a user waits for: whole-process CPU time of `hydro simulate circuits/crane.yaml` (figures
included, and a scripted run's --no-figures) with a warm and with an empty compile cache, against the same run's baseline
`python -c "import numpy, scipy.integrate"`, and the peak memory of a 112-design batch.

Run:  python bench/bench_startup.py [--runs 5]     (public tools only: subprocess, resource)
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CRANE = ROOT / "circuits" / "crane.yaml"
HYDRO = [sys.executable, "-c", "import sys; from cli.main import main; sys.argv[0] = 'hydro'; main()"]


def child_env(extra=None) -> dict:
    """The environment a user's shell gives: Python's default bytecode cache on (a machine that sets
    PYTHONDONTWRITEBYTECODE recompiles hydro's 9 000 lines on every run, 0.05-0.08 s, which no
    installed copy does: pip writes the .pyc files at install)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    return {**env, **(extra or {})}


def cpu_seconds(cmd, env=None) -> float:
    """User + system CPU seconds of one child process, run to its end."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT, env=child_env(env))
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def median_cpu(cmd, runs, env_of=lambda: None) -> float:
    return statistics.median(cpu_seconds(cmd, env_of()) for _ in range(runs))


BATCH = """
import resource, sys
sys.path.insert(0, {root!r})
import numpy as np
from hydrolib.api import load_model
from hydrolib.analyses.metrics import read_metrics, signals_of
from hydrolib.solve.simulate import simulate_batch
model, values = load_model({crane!r})
grid = [{{**values, "psi": p, "cv_bt": c}} for p in (1, 1.5, 2, 2.5, 3, 4, 5) for c in np.linspace(0.5e-6, 2e-6, 16)]
simulate_batch(model, grid[:2])
keep = signals_of(read_metrics(model)) if sys.argv[1] == "keep" else None
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
sols = simulate_batch(model, grid, keep=keep)
print((resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024)
"""


def batch_peak_mb(mode: str) -> float:
    code = BATCH.format(root=str(ROOT), crane=str(CRANE))
    out = subprocess.run([sys.executable, "-c", code, mode], check=True, capture_output=True, text=True, cwd=ROOT)
    return float(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    runs = ap.parse_args().runs
    with tempfile.TemporaryDirectory() as out:
        sim = HYDRO + ["simulate", str(CRANE), "--out", out]
        cpu_seconds(sim)   # the warm cache exists
        base = median_cpu([sys.executable, "-c", "import numpy, scipy.integrate"], runs)
        warm = median_cpu(sim, runs)
        cold = median_cpu(sim, runs, lambda: {"HYDRO_CACHE_DIR": tempfile.mkdtemp(prefix="hydro-cold-")})
        # a scripted run (--no-figures) draws nothing and imports no matplotlib
        bare = median_cpu(sim + ["--no-figures"], runs)
        bare_cold = median_cpu(sim + ["--no-figures"], runs,
                               lambda: {"HYDRO_CACHE_DIR": tempfile.mkdtemp(prefix="hydro-cold-")})
    print(f"CPU seconds, median of {runs} (whole process):")
    print(f"  baseline  python -c 'import numpy, scipy.integrate'   {base:6.2f} s")
    print(f"  hydro simulate crane.yaml, warm cache                 {warm:6.2f} s  = {warm / base:5.1f} x baseline"
          "  (goal <= 1.5)")
    print(f"  hydro simulate crane.yaml, empty compile cache        {cold:6.2f} s  = {cold / base:5.1f} x baseline"
          "  (goal <= 3)")
    print(f"  the same, --no-figures, warm cache                    {bare:6.2f} s  = {bare / base:5.1f} x baseline")
    print(f"  the same, --no-figures, empty compile cache           {bare_cold:6.2f} s  = {bare_cold / base:5.1f} x baseline")
    keep, full = batch_peak_mb("keep"), batch_peak_mb("full")
    print(f"112-design batch, peak memory growth: {keep:.0f} MB keeping the metrics' signals, {full:.0f} MB keeping "
          "everything (goal <= 200 MB)")
    print("optimisation at default settings, 20 seeds: python bench/bench_optimize.py")


if __name__ == "__main__":
    main()
