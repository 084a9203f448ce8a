# Test circuit: a load lifted by a cylinder fed through an orifice from a pressure the data give.
# Independent data for it come from tests/independent.py (own formulas and solver).
name: orifice_lift
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  source: {type: pressure_source}
  feed: {type: orifice, flow_coefficient: 1.0e-7 m^3/s/Pa^0.5}
  tank: {type: tank}
  cylinder:
    type: cylinder
    piston_diameter: 63 mm
    rod_diameter: 36 mm
    stroke: 1 m
    piston_dead_volume: 0.5 l
    rod_dead_volume: 0.5 l
    friction_velocity: 5 mm/s
  load: {type: mass, mass: 1000 kg, initial_position: 0.1 m}
connections:
  supply: [source.out, feed.a]
  piston_side: [feed.b, cylinder.piston]
  rod_side: [tank.t, cylinder.rod]
  rod: [cylinder.mech, load.mech]
  ps: [source.value]
initial: {piston_side: hold}
inputs:
  ps: {net: ps, unit: bar}
outputs:
  p: {signal: piston_side.p, unit: bar}
  s: {signal: rod.s, unit: mm}
metrics: {t_end: 4 s}
calibration:
  fit:
    feed.flow_coefficient: {min: 0.3e-7 m^3/s/Pa^0.5, max: 3.0e-7 m^3/s/Pa^0.5}
  starts: 1
