"""Long duty cycles: the peak memory (ru_maxrss of the child) and the wall time of
`hydro simulate circuits/crane.yaml --t-end T --output-rate R` for a few T and R, against the
25 s cycle at the default rate in the same run. A run beyond 2e7 values goes to disk a chunk at a
time (hydrolib/solve/stored.py), so its memory stays bounded whatever T.

Run:  python bench/bench_long_run.py     (public tools only: subprocess, resource)
"""
from __future__ import annotations

import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CRANE = ROOT / "circuits" / "crane.yaml"
HYDRO = [sys.executable, "-c", "import sys; from cli.main import main; sys.argv[0] = 'hydro'; main()"]
CASES = [("25 s cycle, 1000 Hz", []), ("1e4 s, 100 Hz", ["--t-end", "1e4", "--output-rate", "100"]),
         ("1e4 s, 1000 Hz (capped to 5e6 rows)", ["--t-end", "1e4"]), ("1e5 s, 10 Hz", ["--t-end", "1e5", "--output-rate", "10"])]


def measure(args: list[str]) -> tuple[float, float, int]:
    """(wall [s], peak RSS of the child [MB], results.csv bytes)."""
    with tempfile.TemporaryDirectory() as out:
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        t0 = time.perf_counter()
        subprocess.run([*HYDRO, "simulate", str(CRANE), "--out", out, *args], check=True, cwd=ROOT,
                       capture_output=True)
        wall = time.perf_counter() - t0
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        size = (Path(out) / "results.csv").stat().st_size
    # ru_maxrss of the children is the largest of any child so far: run the cases smallest first
    return wall, max(peak, before) / 1024, size


def main() -> None:
    print("| run | wall [s] | peak memory [MB] | results.csv [MB] |")
    print("|---|---:|---:|---:|")
    for name, args in CASES:
        wall, peak, size = measure(args)
        print(f"| {name} | {wall:.1f} | {peak:.0f} | {size / 1e6:.0f} |")


if __name__ == "__main__":
    main()
