# The counterbalance-valve bench test of the paper's section 3.4 (Fig. 4-5), as
# the reference problem fixes it. Data may drive Q, p1 and p3; p2 is compared.
name: cbv_bench
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
parameters:
  spring_stiffness: {value: 295 bar, doc: CBV normalised spring stiffness k_s (paper finds 295 bar)}
components:
  pump: {type: flow_source}
  hose: {type: volume, volume: 1 l}                 # (ref) V_in at the load port
  cbv:
    type: counterbalance_valve
    pilot_ratio: 5
    crack_pressure: 180 bar
    spring_stiffness: $spring_stiffness
    nominal_flow: 120 l/min                          # 16 bar at 120 l/min fully open: Cv = 1.58e-6
    nominal_pressure_drop: 16 bar
    check_flow_coefficient: 1.58e-6 m^3/s/Pa^0.5     # reverse-biased, carries no flow
  pilot: {type: pressure_source}
  outlet: {type: pressure_source}
  flow_ramp:                                          # (ref) 0 → 100 l/min over 20 s from t = 1 s
    type: profile
    points: [[0 s, 0 l/min], [1 s, 0 l/min], [21 s, 100 l/min]]
  pilot_pressure: {type: profile, points: [[0 s, 25 bar]]}
  tank_line:                                          # (ref) p1 = 1 bar + 2 bar·(Q/100 l/min)²
    type: profile
    points: [[0 s, 1 bar], [1 s, 1 bar], [6 s, 1.125 bar], [11 s, 1.5 bar], [16 s, 2.125 bar], [21 s, 3 bar]]
connections:
  load: [pump.out, hose.a, cbv.load]
  valve_port: [cbv.valve, outlet.out]
  pilot_port: [cbv.pilot, pilot.out]
  Q: [flow_ramp.out, pump.value]
  p1: [tank_line.out, outlet.value]
  p3: [pilot_pressure.out, pilot.value]
inputs:
  Q: {net: Q, unit: l/min}
  p1: {net: p1, unit: bar}
  p3: {net: p3, unit: bar}
outputs:
  p2: {signal: load.p, unit: bar}
metrics: {t_end: 25 s}

calibration:                       # section 3.4: the spring stiffness is the unknown
  fit:
    spring_stiffness: {min: 50 bar, max: 1000 bar}
  starts: 2
