# Teaching circuit: a cylinder driven at a prescribed speed against a held chamber pressure.
# The rod force is F = p A_p - (F_s + C_p |p A_p|) · sign(v) (eq. 8-9), once |v| > v_0.
name: friction_bench
fluid: {bulk_modulus: 1.0e9 Pa}
components:
  chamber: {type: pressure_source, pressure: 10 bar}
  tank: {type: tank}
  cylinder:
    type: cylinder
    piston_diameter: 50 mm
    rod_diameter: 25 mm
    stroke: 0.5 m
    piston_dead_volume: 0.1 l
    rod_dead_volume: 0.1 l
    static_friction: 100 N
    pressure_friction: 0.02
  drive: {type: motion_source, position: 0.2 m, velocity: 0.05 m/s}
connections:
  piston_side: [chamber.out, cylinder.piston]
  rod_side: [tank.t, cylinder.rod]
  rod: [cylinder.mech, drive.mech]
outputs:
  F: {signal: cylinder.force, unit: N}
metrics: {t_end: 0.1 s}
