# A load-sensing supply: a variable pump holds its outlet a margin above the highest work-port
# pressure, which a shuttle valve picks from A and B (held at the load pressure while the valve is
# centred, so the pump stands by at load + margin with no flow). The open metering edge P→A then always sees the margin, so the lifting speed is
# ξ(u)·Cv·sqrt(Δp_LS)/A_p whatever the load, with no compensator in the valve and no flow over a
# relief valve: the pump delivers only what the valve passes (Jelali & Kroll ch. 3).
name: ls_lift
description: Load-sensing pump supplying a 4/3 directional valve that lifts a load (teaching circuit)
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
parameters:
  mass: {value: 1500 kg, doc: lifted load}
components:
  tank: {type: tank}
  pump:
    type: variable_pump
    control: load_sensing
    displacement: 16 cm^3/rev       # 22.8 l/min at 1500 rpm and η_v = 0.95
    speed: 1500 rpm
    margin_pressure: 20 bar
    control_band: 20 bar            # (chosen) 5 bar here sets the load oscillating: LS loop gain too high
    leakage_coefficient: 0.01 l/min/bar   # (chosen) what the pump makes up at standby
    initial_fraction: 0
  relief: {type: pilot_relief_valve, crack_pressure: 250 bar, nominal_flow: 60 l/min, nominal_pressure_drop: 260 bar}
  pump_line: {type: volume, volume: 1 l}
  valve:
    type: valve_4_3
    centre: closed
    rated_flow: 30 l/min            # per metering edge at 20 bar, the LS margin
    rated_pressure_drop: 20 bar
    overlap: 0.05
  shuttle: {type: shuttle_valve, flow_coefficient: 1.0e-7 m^3/s/Pa^0.5}
  ls_line: {type: volume, volume: 0.05 l}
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
  suction: [tank.t, pump.inlet, relief.T, valve.T]
  supply_line: [pump.outlet, relief.P, pump_line.a, valve.P]
  piston_side: [valve.A, cylinder.piston, shuttle.A]
  rod_side: [valve.B, cylinder.rod, shuttle.B]
  load_sense: [shuttle.C, ls_line.a, pump.load_sense]
  rod: [cylinder.mech, load.mech]
  u: [command.out, valve.command]
initial:
  piston_side: hold
  supply_line: 67 bar             # standby: the held load's 47 bar plus the margin
  load_sense: 47 bar
outputs:
  p_pump: {signal: supply_line.p, unit: bar}
  p_ls: {signal: load_sense.p, unit: bar}
  p_piston: {signal: piston_side.p, unit: bar}
  s: {signal: rod.s, unit: m}
  v: {signal: rod.v, unit: m/s}
metrics:
  t_end: 4 s
  v_lift: {kind: mean, signal: v, window: [1.5 s, 2.5 s], doc: steady lifting speed}
  p_pump_lift: {kind: mean, signal: p_pump, window: [1.5 s, 2.5 s], doc: pump pressure while lifting}
  p_ls_lift: {kind: mean, signal: p_ls, window: [1.5 s, 2.5 s], doc: load-sense pressure while lifting}
  p_standby: {kind: final, signal: p_pump, window: [3.5 s, 4 s], doc: "pump standby pressure, valve centred"}
  s_end: {kind: final, signal: s, window: [3.5 s, 4 s], doc: final position}
sizing:
  max_force: 20 kN
  efficiency: 0.9
  inlet_pressure: 200 bar
  return_pressure: 0 bar
  relief_margin: 30 bar            # (chosen) relief setting above the working pressure
  max_velocity: 0.1 m/s
  buckling_safety: 4
  youngs_modulus: 2.1e11 Pa
  buckling_length: 1.1 m           # (chosen) pin to pin at full stroke
  load_cases: [1500 kg, 500 kg]
