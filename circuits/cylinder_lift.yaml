# Teaching circuit: a pump lifting a mass with a cylinder, rod side to tank.
# Steady speed v = Q/A_p, pressure (m g + b v)/A_p; natural frequency ω = sqrt(β A_p² / (V1 m)).
# A viscous friction effect (b) damps the flow step's ringing (ζ ≈ 0.08).
name: cylinder_lift
fluid: {bulk_modulus: 1.0e9 Pa}
parameters:
  flow: {value: 20 l/min, doc: pump flow}
components:
  pump: {type: flow_source, flow: $flow}
  tank: {type: tank}
  cylinder:
    type: cylinder
    piston_diameter: 63 mm
    rod_diameter: 36 mm
    stroke: 1 m
    piston_dead_volume: 0.2 l
    rod_dead_volume: 0.2 l
    effects: {viscous_friction: {coefficient: 2e4 N*s/m}}
  load: {type: mass, mass: 1000 kg, initial_position: 0.1 m}
connections:
  piston_side: [pump.out, cylinder.piston]
  rod_side: [tank.t, cylinder.rod]
  rod: [cylinder.mech, load.mech]
initial:
  piston_side: hold
outputs:
  p: {signal: piston_side.p, unit: bar}
  s: {signal: rod.s, unit: m}
metrics: {t_end: 2 s}
