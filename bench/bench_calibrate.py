"""Whole-process wall time of `hydro calibrate`: the crane cycle with 1 % entrained air (data made
by hydro, as tests/test_calibrate.py makes it) and the real seal data at 1 and 5 bar (goals: crane
≤ 15 s, seal ≤ 10 s); the three-record seal (1, 5 and 7 bar) and the independent crane of
tests/independent.py with 1.5 % air at ψ = 1.5 (goals: 10 s each). Median of 3, the compile cache warm.

Run:  python bench/bench_calibrate.py [--data FOLDER]   (public tools only: subprocess, time.perf_counter)
FOLDER holds oring_1bar.csv, oring_5bar.csv and oring_7bar.csv (default tests/data/seal_friction,
which has no 7 bar record: the three-record case is then skipped, and says so).
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.independent import crane_run  # noqa: E402
from tests.synthetic import STABLE, crane_data  # noqa: E402

HYDRO = [sys.executable, "-c", "import sys; from cli.main import main; sys.argv[0] = 'hydro'; main()"]


def wall(args) -> float:
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        subprocess.run(HYDRO + [*map(str, args), "--out", out], check=True, capture_output=True, cwd=ROOT)
        return time.perf_counter() - t0


def main(runs=3):
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", type=Path, default=ROOT / "tests" / "data" / "seal_friction")
    folder = ap.parse_args().data
    with tempfile.TemporaryDirectory() as tmp:
        data = crane_data(Path(tmp) / "crane.csv", {**STABLE, "fluid.entrained_air.on": 1.0,
                                                    "fluid.entrained_air.air_fraction": 0.01})
        sets = [x for k, v in STABLE.items() for x in ("--set", f"{k}={v}")]
        crane = ["calibrate", ROOT / "circuits" / "crane.yaml", data, *sets]
        seal = ["calibrate", ROOT / "circuits" / "seal_friction.yaml", folder / "oring_1bar.csv", folder / "oring_5bar.csv"]
        independent = ["calibrate", ROOT / "circuits" / "crane.yaml",
                       crane_run(Path(tmp) / "independent.csv", psi=1.5, cv_bt=0.85e-6, seed=0, air=0.015),
                       "--set", "psi=1.5", "--set", "cv_bt=0.85e-6"]
        cases = [("crane, 1 % air (hydro's data)", crane, 15.0), ("seal, 1 + 5 bar (real)", seal, 10.0),
                 ("independent crane, 1.5 % air", independent, 10.0)]
        if (folder / "oring_7bar.csv").exists():
            cases.insert(2, ("seal, 1 + 5 + 7 bar (real)", [*seal, folder / "oring_7bar.csv"], 10.0))
        else:
            print(f"seal, 1 + 5 + 7 bar: skipped, no oring_7bar.csv in {folder} (give --data)")
        wall(seal)   # compile caches warm
        for name, args, goal in cases:
            w = statistics.median(wall(args) for _ in range(runs))
            print(f"hydro calibrate {name}: {w:5.1f} s wall, median of {runs} (goal <= {goal:g} s)")


if __name__ == "__main__":
    main()
