"""A machine of n functions on one load-sensing pump, as a circuit file: each a flow-sharing section,
a cylinder and its own load, all on one command. The shared pump line and LS line couple every
section, which is what grows a coloured difference Jacobian (tests/test_jacobian.py, and
bench/bench_jacobian.py, which measures it)."""
from __future__ import annotations

HEAD = """name: ls_machine_{n}
description: {n} functions on one LS pump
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
    """The circuit of n functions (2 ... 8 measured); its loads 2 t to 10 t."""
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
