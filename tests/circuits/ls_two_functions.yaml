# Two functions on one load-sensing pump through a flow-sharing (post-compensated, LUDV) block:
# a heavy lift (10 t on a 100 mm bore, about 125 bar) and a light one (2 t on 80 mm, about 40 bar).
# Both are commanded alike, u = 0.4 and then u = 1, with the pump large enough to keep its margin,
# so each section passes ξ(u)·Cv·√Δp whatever its load. tests/test_load_sense.py checks the flows
# and pressures against the LUDV principle worked out by hand.
name: ls_two_functions
description: Two cylinders on one LS pump through a flow-sharing valve block (test circuit)
fluid: {bulk_modulus: 1.2e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  tank: {type: tank}
  pump:
    type: variable_pump
    control: load_sensing
    displacement: 100 cm^3/rev      # 142 l/min at 1500 rpm: more than both sections ask
    speed: 1500 rpm
    margin_pressure: 20 bar
    pressure_setting: 280 bar
    control_band: 20 bar
    initial_fraction: 0
  pump_line: {type: volume, volume: 0.5 l}
  relief: {type: pilot_relief_valve, crack_pressure: 300 bar, nominal_flow: 150 l/min, nominal_pressure_drop: 310 bar}
  ls_line: {type: volume, volume: 0.5 l}   # (chosen) with 0.05 l the heavy lift hunts at 2.2 Hz with the pump's LS loop at u = 0.4
  ls_bleed: {type: orifice, nominal_flow: 0.5 l/min, nominal_pressure_drop: 200 bar}
  heavy_valve: {type: valve_4_3, compensator: flow_sharing, rated_flow: 40 l/min, rated_pressure_drop: 20 bar}
  light_valve: {type: valve_4_3, compensator: flow_sharing, rated_flow: 40 l/min, rated_pressure_drop: 20 bar}
  heavy_cyl: {type: cylinder, piston_diameter: 100 mm, rod_diameter: 56 mm, stroke: 1 m,
              piston_dead_volume: 0.4 l, rod_dead_volume: 0.4 l}
  light_cyl: {type: cylinder, piston_diameter: 80 mm, rod_diameter: 45 mm, stroke: 1 m,
              piston_dead_volume: 0.3 l, rod_dead_volume: 0.3 l}
  heavy_load: {type: mass, mass: 10000 kg, initial_position: 0.1 m}
  light_load: {type: mass, mass: 2000 kg, initial_position: 0.1 m}
  u: {type: profile, points: [[0 s, 0], [0.5 s, 0], [0.8 s, 0.4], [3 s, 0.4], [3.3 s, 1], [5 s, 1], [5.3 s, 0]]}
connections:
  suction: [tank.t, pump.inlet, relief.T, ls_bleed.b, heavy_valve.T, light_valve.T]
  gallery: [pump.outlet, pump_line.a, relief.P, heavy_valve.P, light_valve.P]
  load_sense: [ls_line.a, ls_bleed.a, pump.load_sense, heavy_valve.LS, light_valve.LS]
  heavy_piston: [heavy_valve.A, heavy_cyl.piston]
  heavy_rod: [heavy_valve.B, heavy_cyl.rod]
  heavy_mech: [heavy_cyl.mech, heavy_load.mech]
  light_piston: [light_valve.A, light_cyl.piston]
  light_rod: [light_valve.B, light_cyl.rod]
  light_mech: [light_cyl.mech, light_load.mech]
  cmd: [u.out, heavy_valve.command, light_valve.command]
initial:
  heavy_piston: hold
  light_piston: hold
  heavy_rod: 5 bar
  light_rod: 5 bar
  gallery: 20 bar
  load_sense: 0 bar
outputs:
  p_pump: {signal: gallery.p, unit: bar}
  p_ls: {signal: load_sense.p, unit: bar}
  v_heavy: {signal: heavy_mech.v, unit: m/s}
  v_light: {signal: light_mech.v, unit: m/s}
metrics:
  t_end: 5.5 s
  v_heavy_fine: {kind: mean, signal: v_heavy, window: [2.5 s, 3 s], doc: heavy lift speed at u = 0.4}
  v_light_fine: {kind: mean, signal: v_light, window: [2.5 s, 3 s], doc: light lift speed at u = 0.4}
