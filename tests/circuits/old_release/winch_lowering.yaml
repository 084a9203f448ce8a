# An offshore winch lowering a load: a hydraulic motor on the drum, a counterbalance (brake)
# valve on the motor's load side, a pressure-compensated valve and its pilot line.
# Held: the CBV is shut and the drum does not move. Lowering at u = -0.5, steady: the rope speed
# is set by the metering edge, r ω = ξ(u)·Q_rated / D (the compensator holds p_0 across it).
name: winch_lowering
description: Winch lowering a load through a motor and a counterbalance (brake) valve
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
parameters:
  load: {value: 1000 kg, doc: mass on the rope}
components:
  supply: {type: supply, pressure: 200 bar}
  tank: {type: tank}
  valve:
    type: directional_valve
    bandwidth: 40 rad/s
    damping: 0.8
    rated_flow: 60 l/min
    flow_coefficient_bt: 1.5e-6 m^3/s/Pa^0.5
    compensator_pressure: 7 bar
    edges:
      PB: {overlap: 0.1}
      PA: {overlap: 0.1}
      AT: {overlap: 0.05}
      BT: {overlap: 0.05}
  hoist_line: {type: volume, volume: 0.5 l}
  lower_line: {type: volume, volume: 0.5 l}
  load_line: {type: volume, volume: 0.3 l}             # motor port A to the flange-mounted brake valve
  brake:
    type: counterbalance_valve
    pilot_ratio: 1.5                 # ψ = 4 here oscillates and cavitates the pilot side (the paper's lesson)
    crack_pressure: 200 bar
    spring_stiffness: 300 bar
    flow_coefficient: 1.6e-6 m^3/s/Pa^0.5
    check_flow_coefficient: 1.6e-6 m^3/s/Pa^0.5
  motor: {type: hydraulic_motor, displacement: 1000 cm^3/rev, hydromechanical_efficiency: 0.95}
  drum: {type: winch_drum, radius: 0.2 m, inertia: 20 kg*m^2, load_mass: $load}
  command:
    type: profile
    points: [[0 s, 0], [1 s, 0], [1.5 s, -0.5], [6 s, -0.5], [6.5 s, 0]]
connections:
  supply_line: [supply.p, valve.P]
  return_line: [tank.t, valve.T]
  valve_b: [valve.B, hoist_line.a, brake.valve]        # the hoist side, behind the brake valve
  load_side: [brake.load, motor.A, load_line.a]          # holds the load's torque
  lower_side: [valve.A, lower_line.a, motor.B, brake.pilot]
  shaft: [motor.shaft, drum.shaft]
  u: [command.out, valve.command]
initial: {load_side: hold}
outputs:
  p_load: {signal: load_side.p, unit: bar}
  p_pilot: {signal: lower_side.p, unit: bar}
  speed: {signal: shaft.speed, unit: rpm}
metrics:
  t_end: 8 s
  drift_held: {kind: peak, signal: drum.rope_position, window: [0 s, 1 s], doc: rope travel while held}
  speed_lowering: {kind: mean, signal: shaft.speed, window: [4 s, 6 s], doc: steady lowering speed}
  p_load_max: {kind: max, signal: p_load, window: [0 s, 8 s], doc: peak load-side pressure}
