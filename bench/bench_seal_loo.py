"""Leave one pressure out on the real O-ring records of ../shared/data/seal_friction/ (issue 28):
for each of the 1, 3, 5 and 7 bar records, `hydro calibrate` on the other three and `hydro
compare` of its calibrated circuit on the one left out, beside the hand fit (the classical law
F = A·p + (c0 + c1·p)·tanh(v/v0), fitted by least squares on the same three records) and the floor
(that law fitted on the left-out record itself). The hand fit and the floor are written here with
scipy and the record's own columns (the rod speed by Savitzky-Golay on s, as the circuit takes it),
not with hydrolib. Each prediction is made both ways: the sensor as zeroed (offset 0), and with
the force offset read where the left-out record starts at rest (hydro: `hydro compare`'s
standstill; the hand fit: the rows before s leaves its first value by 0.05 mm, less 0.1 s,
written here; "-" where that leaves under 5 rows). Too slow for the tests (a calibration on
three records takes 10-60 s).

Run:  python bench/bench_seal_loo.py [--data ../shared/data/seal_friction]
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import savgol_filter

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from hydrolib.analyses.calibrate.run import run_calibration, run_compare  # noqa: E402

PRESSURES = (1, 3, 5, 7)


def record(path: Path):
    """(p [Pa], v [m/s], F [N]) of one record: its own columns, v differentiated from s."""
    d = np.genfromtxt(path, delimiter=",", names=True)
    t, s = d["time_s"], d["s_mm"] * 1e-3
    v = np.gradient(savgol_filter(s, 11, 2), t)
    return d["p_bar"] * 1e5, v, d["F_N"]


def classical(th, rec):
    """F = A·p + (c0 + c1·p/1 bar)·tanh(v/v0), minus the measured F."""
    p, v, f = rec
    a, c0, c1, v0 = th
    return a * p + (c0 + c1 * p / 1e5) * np.tanh(v / v0) - f


def rest_rows(path: Path) -> int:
    """The rows before s leaves its first value by 0.05 mm, less the 0.1 s the speed filter sees ahead."""
    d = np.genfromtxt(path, delimiter=",", names=True)
    moved = np.flatnonzero(np.abs(d["s_mm"] - d["s_mm"][0]) > 0.05)
    end = moved[0] if moved.size else len(d)
    return int(np.searchsorted(d["time_s"], d["time_s"][min(end, len(d) - 1)] - 0.1))


def hand_fit(recs):
    lo, hi = [3e-4, -50.0, -50.0, 1e-5], [7e-4, 50.0, 50.0, 0.05]
    return least_squares(lambda th: np.concatenate([classical(th, r) for r in recs]),
                         [4.9e-4, 2.0, 1.0, 2e-3], bounds=(lo, hi)).x


def rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", type=Path, default=ROOT.parent / "shared" / "data" / "seal_friction")
    ap.add_argument("--prefix", default="oring")
    args = ap.parse_args()
    files = {p: args.data / f"{args.prefix}_{p}bar.csv" for p in PRESSURES}
    recs = {p: record(f) for p, f in files.items()}
    circuit = ROOT / "circuits" / "seal_friction.yaml"
    print("| left out | hydro calibrate → its RMS | effects taken | hand fit | floor | hydro / hand | "
          "hydro, offset at rest | hand fit, offset at rest | sensor offsets | time |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    ratios, hydros, hands = [], [], []
    for held in PRESSURES:
        train = [p for p in PRESSURES if p != held]
        t0 = time.perf_counter()
        with tempfile.TemporaryDirectory() as tmp:
            cal = run_calibration(circuit, [files[p] for p in train], {}, lambda name: Path(tmp) / "cal")
            cmp = run_compare(Path(cal["calibrated_circuit"]), [files[held]], {}, lambda name: Path(tmp) / "cmp")
        took = time.perf_counter() - t0
        hydro = cmp["signals"]["F"]["rms"]
        still = cmp["files"][files[held].stem]["standstill"]["F"]
        hydro_rest = "-" if still["offset"] is None else f"{still['rms']:.3f} N ({still['offset']:+.2f} N)"
        e_hand = classical(hand_fit([recs[p] for p in train]), recs[held])
        hand = rms(e_hand)
        rest = rest_rows(files[held])
        hand_rest = "-" if rest < 5 else f"{rms(e_hand - e_hand[:rest].mean()):.3f} N ({-e_hand[:rest].mean():+.2f} N)"
        sensor = cal["sensor"].get("F", {})
        offsets = "taken" if sensor.get("taken") else ("confounded with " + ", ".join(sensor["confounded_with"])
                                                        if sensor.get("confounded_with") else "not taken")
        floor = rms(classical(hand_fit([recs[held]]), recs[held]))
        effects = ", ".join(s["effect"] for s in cal["selected"]) or "none"
        ratios.append(hydro / hand)
        hydros.append(hydro)
        hands.append(hand)
        print(f"| {held} bar | {hydro:.3f} N | {effects} | {hand:.3f} N | {floor:.3f} N | {hydro / hand:.2f} | "
              f"{hydro_rest} | {hand_rest} | {offsets} | {took:.0f} s |")
    print(f"\nmean: hydro {np.mean(hydros):.3f} N, hand fit {np.mean(hands):.3f} N; hydro / hand: mean "
          f"{np.mean(ratios):.2f}, worst {max(ratios):.2f}")


if __name__ == "__main__":
    main()
