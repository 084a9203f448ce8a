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

HEAD = """name: ls_machine_{n}
description: {n} functions on one LS pump (bench)
fluid: {{bulk_modulus: 1.2e9 Pa, laminar_pressure_drop: 0.2 bar}}
components:
  tank: {{type: tank}}
  pump: {{type: variable_pump, control: load_sensing, displacement: {disp} cm^3/rev, speed: 1500 rpm,
          margin_pressure: 20 bar, pressure_setting: 280 bar, control_band: 20 bar, initial_fraction: 0}}
  pump_line: {{type: volume, volume: 0.5 l}}
  relief: {{type: pilot_relief_valve, crack_pressure: 300 bar, nominal_flow: 150 l/min, nominal_pressure_drop: 310 bar}}
  ls_line: {{type: volume, volume: 0.5 l}}
  ls_bleed: {{type: orifice, nominal_flow: 0.5 l/min, nominal_pressure_drop: 200 bar}}
  u: {{type: profile, points: [[0 s, 0], [0.5 s, 0], [0.8 s, 0.4], [3 s, 0.4], [3.3 s, 1], [5 s, 1], [5.3 s, 0]]}}
"""
SECTION = """  valve_{k}: {{type: valve_4_3, compensator: flow_sharing, rated_flow: 40 l/min, rated_pressure_drop: 20 bar}}
  cyl_{k}: {{type: cylinder, piston_diameter: 100 mm, rod_diameter: 56 mm, stroke: 1 m,
            piston_dead_volume: 0.4 l, rod_dead_volume: 0.4 l}}
  load_{k}: {{type: mass, mass: {mass} kg, initial_position: 0.1 m}}
"""


def machine_yaml(n: int) -> str:
    text = HEAD.format(n=n, disp=50 * n)
    text += "".join(SECTION.format(k=k, mass=2000 + 8000 * k // max(1, n - 1)) for k in range(n))
    k_all = range(n)
    text += "connections:\n"
    text += "  suction: [tank.t, pump.inlet, relief.T, ls_bleed.b, " + ", ".join(f"valve_{k}.T" for k in k_all) + "]\n"
    text += "  gallery: [pump.outlet, pump_line.a, relief.P, " + ", ".join(f"valve_{k}.P" for k in k_all) + "]\n"
    text += "  load_sense: [ls_line.a, ls_bleed.a, pump.load_sense, " + ", ".join(f"valve_{k}.LS" for k in k_all) + "]\n"
    for k in k_all:
        text += (f"  piston_{k}: [valve_{k}.A, cyl_{k}.piston]\n  rod_{k}: [valve_{k}.B, cyl_{k}.rod]\n"
                 f"  mech_{k}: [cyl_{k}.mech, load_{k}.mech]\n")
    text += "  cmd: [u.out, " + ", ".join(f"valve_{k}.command" for k in k_all) + "]\n"
    text += "initial:\n  gallery: 20 bar\n  load_sense: 0 bar\n"
    text += "".join(f"  piston_{k}: hold\n  rod_{k}: 5 bar\n" for k in k_all)
    text += "outputs:\n  p_pump: {signal: gallery.p, unit: bar}\nmetrics:\n  t_end: 5.5 s\n"
    return text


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
