# A counterbalance valve holding a load, then lowering it when its pilot is pressurised.
# Held: p2 = m g / A_p is below cracking, the valve is shut and the load stays put.
# Lowering (steady): ξ = (p2 + ψ p_pilot - p_cr)/k_s (eq. 13) and A_p |v| = ξ Cv sqrt(p2).
name: cbv_lowering
description: A CBV holding a load and lowering it under a pilot pressure (teaching circuit)
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
parameters:
  mass: {value: 8000 kg, doc: the held load}
components:
  tank: {type: tank}
  drain: {type: tank}
  cbv:
    type: counterbalance_valve
    pilot_ratio: 3
    crack_pressure: 150 bar
    spring_stiffness: 300 bar
    nominal_flow: 120 l/min          # datasheet point: 16 bar fully open
    nominal_pressure_drop: 16 bar
    check_flow_coefficient: 1.58e-6 m^3/s/Pa^0.5
  cylinder:
    type: cylinder
    piston_diameter: 100 mm
    rod_diameter: 56 mm
    stroke: 1 m
    piston_dead_volume: 0.5 l
    rod_dead_volume: 0.5 l
  load: {type: mass, mass: $mass, initial_position: 0.8 m}
  pilot_source: {type: pressure_source}
  pilot_profile:
    type: profile
    points: [[0 s, 0 bar], [1 s, 0 bar], [1.5 s, 30 bar], [4 s, 30 bar], [4.5 s, 0 bar]]
connections:
  piston_side: [cbv.load, cylinder.piston]
  valve_port: [cbv.valve, drain.t]
  rod_side: [tank.t, cylinder.rod]
  pilot_port: [cbv.pilot, pilot_source.out]
  pilot_value: [pilot_profile.out, pilot_source.value]
  rod: [cylinder.mech, load.mech]
initial:
  piston_side: hold
outputs:
  p2: {signal: piston_side.p, unit: bar}
  s: {signal: rod.s, unit: m}
  v: {signal: rod.v, unit: m/s}
metrics:
  t_end: 6 s
  drift_held: {kind: integral, signal: v, window: [0 s, 1 s], doc: travel while held}
  v_lower: {kind: mean, signal: v, window: [3 s, 4 s], doc: steady lowering speed}
  xi_lower: {kind: mean, signal: cbv.opening, window: [3 s, 4 s], doc: CBV opening while lowering}
  travel_after: {kind: integral, signal: v, window: [5 s, 6 s], doc: travel after the pilot is released}
sizing:
  max_force: 100 kN
  efficiency: 0.9
  crack_factor: 1.3
  rod_side_margin: 20 bar
  pilot_ratios: [3, 4.5, 8]
  cbv_datasheet: {flow: 120 l/min, pressure_drop: 16 bar}
