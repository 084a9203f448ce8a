"""Calibration of the crane on data from the independent model of tests/independent.py (its own
formulas and LSODA, from ../shared/reference/crane.md), one catalogue effect at a time, two noise
seeds, at the issue's design (ψ = 1.5, Cv_BT = 0.85e-6), the paper's oscillating one (ψ = 3) and a damped one
(ψ = 5, Cv_BT = 0.7e-6):
what is selected first and alone, and the parameter recovered; and one law outside the catalogue
(a notched return edge), which should come out as the DCV's edge dictionary. Too slow for the tests
(10-100 s a calibration); tests/test_calibrate_independent.py runs most cases at ψ = 1.5.

Run:  python bench/bench_calibrate_independent.py [--seeds 2]
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hydrolib.analyses.calibrate.run import run_calibration  # noqa: E402
from tests.independent import crane_run  # noqa: E402

CASES = [  # (effect, kwargs of the independent model, qualified parameter, true value in the JSON unit)
    (None, {}, None, None),
    ("entrained_air", {"air": 0.015}, "fluid.entrained_air.air_fraction", 0.015),
    ("leakage", {"leakage": 5e-13}, "cylinder.leakage.coefficient", 5e-13 * 6e4 * 1e5),   # l/min/bar
    ("viscous_friction", {"viscous": 2e5}, "cylinder.viscous_friction.coefficient", 2e5),  # N·s/m
    ("deadband", {"overlap": 0.04}, "dcv.deadband.extra_overlap", 0.04),                  # 14 % for 10 %
    ("resistance", {"hose": 4e8}, "line_volume.resistance.coefficient", 4e8),              # Pa·s/m³
    ("flow_force", {"flow_force": 0.2}, "cbv.flow_force.gain", 0.2),
    ("hysteresis", {"band": 10e5}, "cbv.hysteresis.band", 10.0),                          # bar
    ("direction_friction", {"uneven": 2000.0}, "cylinder.direction_friction.difference", 1.0),  # kN: Δ = 2 kN / 2
    ("cavitation", {"cavitation": True}, None, None),          # a vapour volume at -0.97 bar: no parameter
    # outside the catalogue: the return edge (the paper's B→T, ISO's A→T) with a metering notch, 0.15·4ξ(1 − ξ) more opening; found as
    # the DCV's edge dictionary, whose notch coefficient is then 0.15·Cv_BT·√(100 bar) [l/min]
    ("notch", {"notch": 0.15}, "dcv.edge_terms.notch_at", lambda cv: 0.15 * cv * 1e7 ** 0.5 * 6e4),
]
DESIGNS = {"psi=1.5, cv_bt=0.85e-6": (1.5, 0.85e-6), "psi=3, cv_bt=2e-6": (3.0, 2e-6),
           "psi=5, cv_bt=0.7e-6": (5.0, 0.7e-6)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--design", choices=list(DESIGNS), action="append", help="only these designs (default: all)")
    ap.add_argument("--effect", action="append", help="only these effects ('none' for the clean case; default: all)")
    args = ap.parse_args()
    seeds = range(args.seeds)
    print(f"{'design':24s} {'effect in the data':18s} {'seed':>4s}  {'selected':40s} {'recovered':>12s} {'wall':>6s}")
    for label, (psi, cv) in DESIGNS.items():
        if args.design and label not in args.design:
            continue
        for effect, kw, name, truth in CASES:
            if args.effect and (effect or "none") not in args.effect:
                continue
            for seed in seeds:
                with tempfile.TemporaryDirectory() as tmp:
                    data = crane_run(Path(tmp) / "crane.csv", psi=psi, cv_bt=cv, seed=seed, **kw)
                    t0 = time.perf_counter()
                    r = run_calibration(ROOT / "circuits" / "crane.yaml", [data], {"psi": str(psi), "cv_bt": str(cv)},
                                        lambda n: Path(tmp) / "out")
                    wall = time.perf_counter() - t0
                got = [f"{s['component']}.{s['effect']}" for s in r["selected"]]
                true = truth(cv) if callable(truth) else truth
                rec = f"{r['fit'][name]['value'] / true - 1:+.1%}" if name and name in r["fit"] else "-"
                print(f"{label:24s} {effect or 'none':18s} {seed:4d}  {', '.join(got) or 'none':40s} {rec:>12s} "
                      f"{wall:5.0f}s", flush=True)


if __name__ == "__main__":
    main()
