# A pressure-compensated directional valve lifting a load with a cylinder (no CBV).
# The compensator holds p_0 across the metering edge, so the flow is ξ(u)·Q_rated whatever the
# load: with u = 0.6 and a 10 % overlap, ξ = (0.6 - 0.1)/0.9 and v = ξ·Q_rated/A_p (eq. 6, 18).
name: valve_lift
description: Pressure-compensated valve lifting a load (teaching circuit)
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
parameters:
  mass: {value: 1500 kg, doc: lifted load}
components:
  supply: {type: supply, pressure: 160 bar}
  tank: {type: tank}
  valve:
    type: directional_valve
    bandwidth: 60 rad/s
    damping: 0.8
    rated_flow: 40 l/min            # at the compensator pressure (eq. 6)
    flow_coefficient_bt: 3.4e-7 m^3/s/Pa^0.5
    compensator_pressure: 7 bar
    edges:
      PB: {overlap: 0.1}
      PA: {overlap: 0.1}
      AT: {overlap: 0.05}
      BT: {overlap: 0.05}
  cylinder:
    type: cylinder
    piston_diameter: 63 mm
    rod_diameter: 36 mm
    stroke: 500 mm
    piston_dead_volume: 0.2 l
    rod_dead_volume: 0.2 l
    static_friction: 200 N
  load: {type: mass, mass: $mass, initial_position: 0.05 m}
  command:
    type: profile
    points: [[0 s, 0], [0.5 s, 0], [0.7 s, 0.6], [2.5 s, 0.6], [2.7 s, 0]]
connections:
  supply_line: [supply.p, valve.P]
  return_line: [tank.t, valve.T]
  piston_side: [valve.B, cylinder.piston]
  rod_side: [valve.A, cylinder.rod]
  rod: [cylinder.mech, load.mech]
  u: [command.out, valve.command]
initial:
  piston_side: hold
ratings:                           # (chosen) a 210 bar cylinder and hoses: warned above it
  piston_side: 210 bar
  rod_side: 210 bar
outputs:
  p_piston: {signal: piston_side.p, unit: bar}
  p_rod: {signal: rod_side.p, unit: bar}
  s: {signal: rod.s, unit: m}
  v: {signal: rod.v, unit: m/s}
metrics:
  t_end: 4 s
  v_lift: {kind: mean, signal: v, window: [1.5 s, 2.5 s], doc: steady lifting speed}
  s_end: {kind: final, signal: s, window: [3.5 s, 4 s], doc: final position}
  overshoot: {kind: overshoot, signal: v, window: [0.5 s, 2.5 s], doc: velocity overshoot}
  settling: {kind: settling_time, signal: v, window: [0.5 s, 2.5 s], doc: velocity settling time (2 %)}
  p_peak: {kind: peak, signal: p_piston, window: [0 s, 4 s], doc: peak piston pressure}
  energy: {kind: energy, signal: supply_line.p, flow: supply_line.q, window: [0 s, 4 s], doc: energy drawn from the supply}
sizing:
  max_force: 20 kN
  efficiency: 0.9
  inlet_pressure: 130 bar
  return_pressure: 0 bar
  buckling_safety: 4
  youngs_modulus: 2.1e11 Pa
  buckling_length: 1.1 m           # (chosen) pin to pin at full stroke
  valve_sizes: [25 l/min, 40 l/min, 60 l/min]
  load_cases: [1500 kg, 500 kg]
