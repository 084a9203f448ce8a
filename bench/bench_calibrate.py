"""Whole-process wall time of `hydro calibrate`: the crane cycle with 1 % entrained air (data made
by hydro, as tests/test_calibrate.py makes it) and the real seal data at 1 and 5 bar. Goals of
issue 12: crane ≤ 15 s, seal ≤ 10 s. Median of 3, the compile cache warm.

Run:  python bench/bench_calibrate.py        (public tools only: subprocess, time.perf_counter)
"""
from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.synthetic import STABLE, crane_data  # noqa: E402

HYDRO = [sys.executable, "-c", "import sys; from cli.main import main; sys.argv[0] = 'hydro'; main()"]


def wall(args) -> float:
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        subprocess.run(HYDRO + [*map(str, args), "--out", out], check=True, capture_output=True, cwd=ROOT)
        return time.perf_counter() - t0


def main(runs=3):
    with tempfile.TemporaryDirectory() as tmp:
        data = crane_data(Path(tmp) / "crane.csv", {**STABLE, "fluid.entrained_air.on": 1.0,
                                                    "fluid.entrained_air.air_fraction": 0.01})
        sets = [x for k, v in STABLE.items() for x in ("--set", f"{k}={v}")]
        crane = ["calibrate", ROOT / "circuits" / "crane.yaml", data, *sets]
        seal = ["calibrate", ROOT / "circuits" / "seal_friction.yaml",
                ROOT / "tests" / "data" / "seal_friction" / "oring_1bar.csv",
                ROOT / "tests" / "data" / "seal_friction" / "oring_5bar.csv"]
        wall(seal)   # compile caches warm
        for name, args, goal in (("crane, 1 % air (hydro's data)", crane, 15.0), ("seal, 1 + 5 bar (real)", seal, 10.0)):
            w = statistics.median(wall(args) for _ in range(runs))
            print(f"hydro calibrate {name}: {w:5.1f} s wall, median of {runs} (goal <= {goal:g} s)")


if __name__ == "__main__":
    main()
