# Meter-out speed control: a load lowered by its own weight through an orifice on the piston side.
# Steady: p = m g / A_p and Q = Cv sqrt(p) = A_p |v|, so v = -Cv sqrt(m g / A_p) / A_p (eq. 4).
# The optimisation finds the orifice that lowers at 50 mm/s: Cv* = 0.05 A_p / sqrt(m g / A_p).
name: meter_out
description: A load lowered through a meter-out orifice (teaching circuit)
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
parameters:
  cv: {value: 2.0e-7 m^3/s/Pa^0.5, doc: meter-out orifice flow coefficient}
  mass: {value: 2000 kg, doc: lowered load}
components:
  tank: {type: tank}
  tank2: {type: tank}
  restrictor: {type: orifice, flow_coefficient: $cv}
  cylinder:
    type: cylinder
    piston_diameter: 80 mm
    rod_diameter: 45 mm
    stroke: 800 mm
    piston_dead_volume: 0.3 l
    rod_dead_volume: 0.3 l
  load: {type: mass, mass: $mass, initial_position: 0.7 m}
connections:
  piston_side: [cylinder.piston, restrictor.a]
  drain: [restrictor.b, tank.t]
  rod_side: [tank2.t, cylinder.rod]
  rod: [cylinder.mech, load.mech]
outputs:
  p: {signal: piston_side.p, unit: bar}
  s: {signal: rod.s, unit: m}
  v: {signal: rod.v, unit: m/s}
metrics:
  t_end: 3 s
  v_lower: {kind: mean, signal: v, window: [2 s, 3 s], doc: steady lowering speed}
  p_peak: {kind: peak, signal: p, window: [0 s, 3 s], doc: peak piston-side pressure}
sizing:                            # eq. 1-2 for this cylinder (no boom: the buckling length is given)
  max_force: 25 kN
  efficiency: 0.9
  inlet_pressure: 100 bar
  return_pressure: 0 bar
  buckling_safety: 4
  youngs_modulus: 2.1e11 Pa
  buckling_length: 1.6 m           # (chosen) pin to pin at full stroke
optimize:
  variables:
    cv: {min: 0.5e-7 m^3/s/Pa^0.5, max: 5.0e-7 m^3/s/Pa^0.5}
  objective:
    - {metric: v_lower, target: -0.05}   # |v - (-50 mm/s)|
  constraints:
    p_peak: {max: 100 bar}
  tolerance: 1.0e-4
  max_evaluations: 60
