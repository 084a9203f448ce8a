# A whole machine: a knuckle-boom loader crane of the kind mounted on timber trucks and forwarders,
# as its hydraulics are publicly described (load-sensing systems in Jelali & Kroll ch. 3; LUDV
# flow-sharing valve blocks in manufacturers' catalogues): four functions on one load-sensing
# variable pump through a post-compensated (flow-sharing) valve block.
# - slew: a hydraulic motor turning the column through its gear (inertia referred to the motor
#   shaft), with cross-port reliefs and anti-cavitation checks;
# - lift (main boom), jib (outer boom) and telescope cylinders, their loads as masses along each
#   rod (the telescope's horizontal: friction and inertia only);
# - a 5 m hose with its wave dynamics from the pump to the valve block, a main relief, an LS line
#   with its bleed.
# Every section's compensator sits after its metering edge and holds the edge's outlet at the
# highest load pressure (the LS line), so each edge sees one Δp: while the pump keeps its margin,
# each function gets ξ(u)·Q_rated whatever its load; when all four ask more than the pump can give
# (the second phase of the cycle), Δp falls for all alike and the flows share in the proportion of
# ξ(u)·Cv, none stops. Values are (chosen) for a 10 t·m class crane where no datasheet is named.
name: loader_crane
description: Knuckle-boom loader crane, four functions on one LS pump with a flow-sharing valve block
fluid: {bulk_modulus: 1.2e9 Pa, laminar_pressure_drop: 0.2 bar}
parameters:
  displacement: {value: 45 cm^3/rev, doc: pump displacement (64 l/min at 1500 rpm)}
  margin: {value: 20 bar, doc: LS margin of the pump}
  lift_mass: {value: 8000 kg, doc: "main boom, jib and load referred to the lift cylinder's rod"}
  jib_mass: {value: 3000 kg, doc: "jib and load referred to the jib cylinder's rod"}
components:
  tank: {type: tank}
  pump:
    type: variable_pump
    control: load_sensing
    displacement: $displacement
    speed: 1500 rpm
    margin_pressure: $margin
    pressure_setting: 230 bar       # (chosen) cut-off below the main relief
    control_band: 20 bar
    leakage_coefficient: 0.01 l/min/bar
    initial_fraction: 0
  pump_line: {type: volume, volume: 0.5 l}
  relief: {type: pilot_relief_valve, crack_pressure: 250 bar, nominal_flow: 100 l/min, nominal_pressure_drop: 260 bar}
  hose:                             # pump to valve block: 5 m of 3/4" hose, 6 segments
    type: transmission_line
    length: 5 m
    inner_diameter: 19 mm
    segments: 6
    initial_pressure: 20 bar
  block: {type: volume, volume: 0.2 l}   # the valve block's inlet gallery
  ls_line: {type: volume, volume: 0.05 l}
  ls_bleed: {type: orifice, nominal_flow: 0.5 l/min, nominal_pressure_drop: 200 bar}
  # the four sections, rated flow at the LS margin (a section's Cv = Q_rated / sqrt(20 bar))
  slew_valve: {type: valve_4_3, compensator: flow_sharing, centre: closed, rated_flow: 30 l/min, rated_pressure_drop: 20 bar}
  lift_valve: {type: valve_4_3, compensator: flow_sharing, centre: closed, rated_flow: 40 l/min, rated_pressure_drop: 20 bar}
  jib_valve: {type: valve_4_3, compensator: flow_sharing, centre: closed, rated_flow: 30 l/min, rated_pressure_drop: 20 bar}
  tele_valve: {type: valve_4_3, compensator: flow_sharing, centre: closed, rated_flow: 25 l/min, rated_pressure_drop: 20 bar}
  slew_motor: {type: hydraulic_motor, displacement: 100 cm^3/rev, hydromechanical_efficiency: 0.9,
               leakage_coefficient: 0.01 l/min/bar}   # (chosen) 1 l/min at 100 bar: it damps the slew
  slew_lines_a: {type: volume, volume: 0.3 l}
  slew_lines_b: {type: volume, volume: 0.3 l}
  slew_relief_a: {type: relief_valve, crack_pressure: 160 bar, nominal_flow: 40 l/min, nominal_pressure_drop: 175 bar}
  slew_relief_b: {type: relief_valve, crack_pressure: 160 bar, nominal_flow: 40 l/min, nominal_pressure_drop: 175 bar}
  slew_check_a: {type: check_valve, crack_pressure: 0.5 bar, nominal_flow: 40 l/min, nominal_pressure_drop: 3 bar}
  slew_check_b: {type: check_valve, crack_pressure: 0.5 bar, nominal_flow: 40 l/min, nominal_pressure_drop: 3 bar}
  column: {type: rotary_inertia, inertia: 5 kg*m^2, viscous_friction: 1 N*m*s/rad}   # at the motor shaft
  lift_cyl: {type: cylinder, piston_diameter: 125 mm, rod_diameter: 70 mm, stroke: 800 mm,
             piston_dead_volume: 0.5 l, rod_dead_volume: 0.5 l, static_friction: 800 N}
  jib_cyl: {type: cylinder, piston_diameter: 100 mm, rod_diameter: 56 mm, stroke: 900 mm,
            piston_dead_volume: 0.4 l, rod_dead_volume: 0.4 l, static_friction: 600 N}
  tele_cyl: {type: cylinder, piston_diameter: 63 mm, rod_diameter: 36 mm, stroke: 1200 mm,
             piston_dead_volume: 0.3 l, rod_dead_volume: 0.3 l, static_friction: 400 N}
  lift_load: {type: mass, mass: $lift_mass, initial_position: 0.1 m}
  jib_load: {type: mass, mass: $jib_mass, initial_position: 0.1 m}
  tele_load: {type: mass, mass: 800 kg, incline: 0 deg, initial_position: 0.1 m}
  # the duty cycle: lift while slewing (the pump keeps its margin), then all four at full command
  # (more than the pump gives: flow sharing), then back to centre and slew back to a stop
  u_slew: {type: profile, points: [[0 s, 0], [0.5 s, 0], [0.8 s, 0.5], [3 s, 0.5], [3.3 s, 1], [6 s, 1], [6.3 s, 0],
                                   [6.8 s, 0], [7.1 s, -0.6], [8.2 s, -0.6], [8.5 s, 0]]}
  u_lift: {type: profile, points: [[0 s, 0], [0.5 s, 0], [0.8 s, 0.6], [3 s, 0.6], [3.3 s, 1], [6 s, 1], [6.3 s, 0]]}
  u_jib: {type: profile, points: [[0 s, 0], [3 s, 0], [3.3 s, 1], [6 s, 1], [6.3 s, 0]]}
  u_tele: {type: profile, points: [[0 s, 0], [3 s, 0], [3.3 s, 1], [6 s, 1], [6.3 s, 0]]}
connections:
  suction: [tank.t, pump.inlet, relief.T, ls_bleed.b, slew_valve.T, lift_valve.T, jib_valve.T, tele_valve.T,
            slew_relief_a.T, slew_relief_b.T, slew_check_a.inlet, slew_check_b.inlet]
  pump_out: [pump.outlet, pump_line.a, relief.P, hose.a]
  gallery: [hose.b, block.a, slew_valve.P, lift_valve.P, jib_valve.P, tele_valve.P]
  load_sense: [ls_line.a, ls_bleed.a, pump.load_sense, slew_valve.LS, lift_valve.LS, jib_valve.LS, tele_valve.LS]
  slew_a: [slew_valve.A, slew_motor.A, slew_lines_a.a, slew_relief_a.P, slew_check_a.outlet]
  slew_b: [slew_valve.B, slew_motor.B, slew_lines_b.a, slew_relief_b.P, slew_check_b.outlet]
  slew_shaft: [slew_motor.shaft, column.shaft]
  lift_piston: [lift_valve.A, lift_cyl.piston]
  lift_rod: [lift_valve.B, lift_cyl.rod]
  lift_mech: [lift_cyl.mech, lift_load.mech]
  jib_piston: [jib_valve.A, jib_cyl.piston]
  jib_rod: [jib_valve.B, jib_cyl.rod]
  jib_mech: [jib_cyl.mech, jib_load.mech]
  tele_piston: [tele_valve.A, tele_cyl.piston]
  tele_rod: [tele_valve.B, tele_cyl.rod]
  tele_mech: [tele_cyl.mech, tele_load.mech]
  cmd_slew: [u_slew.out, slew_valve.command]
  cmd_lift: [u_lift.out, lift_valve.command]
  cmd_jib: [u_jib.out, jib_valve.command]
  cmd_tele: [u_tele.out, tele_valve.command]
initial:                            # the loads held by the closed centres; the pump at standby
  lift_piston: hold
  jib_piston: hold
  tele_piston: hold
  slew_a: 5 bar
  lift_rod: 5 bar
  jib_rod: 5 bar
  tele_rod: 5 bar
  slew_b: 5 bar
  pump_out: 20 bar
  gallery: 20 bar
  load_sense: 0 bar
outputs:
  p_pump: {signal: pump_out.p, unit: bar}
  p_ls: {signal: load_sense.p, unit: bar}
  q_pump: {signal: pump.flow, unit: l/min}
  q_slew: {signal: slew_valve.flow_pa, unit: l/min}
  q_lift: {signal: lift_valve.flow_pa, unit: l/min}
  q_jib: {signal: jib_valve.flow_pa, unit: l/min}
  q_tele: {signal: tele_valve.flow_pa, unit: l/min}
  p_lift: {signal: lift_piston.p, unit: bar}
  p_slew_a: {signal: slew_a.p, unit: bar}
  p_slew_b: {signal: slew_b.p, unit: bar}
  v_lift: {signal: lift_mech.v, unit: m/s}
  v_jib: {signal: jib_mech.v, unit: m/s}
  v_tele: {signal: tele_mech.v, unit: m/s}
  n_slew: {signal: slew_shaft.speed, unit: rpm}
phases:                             # the duty cycle's stretches, for the energy audit (energy.csv)
  lift_and_slew: [0.5 s, 3.3 s]
  all_four: [3.3 s, 6.3 s]
  slew_back: [6.3 s, 10 s]
metrics:
  t_end: 10 s
  q_lift_margin: {kind: mean, signal: q_lift, window: [2 s, 3 s], doc: "lift flow, pump with margin (ξ(0.6)·40 l/min)"}
  q_slew_margin: {kind: mean, signal: q_slew, window: [2 s, 3 s], doc: "slew flow, pump with margin (ξ(0.5)·30 l/min)"}
  q_lift_shared: {kind: mean, signal: q_lift, window: [4.5 s, 6 s], doc: lift flow while the pump saturates}
  q_slew_shared: {kind: mean, signal: q_slew, window: [4.5 s, 6 s], doc: slew flow while the pump saturates}
  q_jib_shared: {kind: mean, signal: q_jib, window: [4.5 s, 6 s], doc: jib flow while the pump saturates}
  q_tele_shared: {kind: mean, signal: q_tele, window: [4.5 s, 6 s], doc: telescope flow while the pump saturates}
  q_pump_shared: {kind: mean, signal: q_pump, window: [4.5 s, 6 s], doc: pump flow while it saturates}
  v_lift_shared: {kind: mean, signal: v_lift, window: [4.5 s, 6 s], doc: lifting speed with all four functions}
  p_pump_peak: {kind: max, signal: p_pump, doc: highest pump pressure}
  p_slew_peak: {kind: max, signal: p_slew_b, doc: highest slew motor pressure (braking)}
  pump_energy: {kind: energy, signal: p_pump, flow: q_pump, doc: hydraulic energy the pump delivers over the cycle}
  slew_valve_loss: {kind: energy_loss, component: slew_valve, doc: what the slew section burns over the cycle}
sizing:                             # the machine's inputs; a function's own under its component's name
  # the pump for the duty table: which functions run together at what share of their full speed,
  # as the cycle commands them; its 45 cm^3/rev passes the first row and fails the second on purpose
  # (all four at full speed): there the flow-sharing block shares out what is missing (tests/test_machine.py)
  duty:
    lift_and_slew: {lift_cyl: 0.6, slew_motor: 0.5}
    all_four: {lift_cyl: 1, jib_cyl: 1, tele_cyl: 1, slew_motor: 1}
  efficiency: 0.9
  inlet_pressure: 200 bar
  return_pressure: 5 bar
  relief_margin: 30 bar
  max_velocity: 0.1 m/s
  buckling_safety: 4
  youngs_modulus: 2.1e11 Pa
  # (chosen) each function's force and full speed: a speed its section passes at the LS margin
  lift_cyl: {max_force: 90 kN, buckling_length: 1.8 m, max_velocity: 0.05 m/s}   # 8 t and its acceleration
  jib_cyl: {max_force: 35 kN, buckling_length: 1.9 m, max_velocity: 0.06 m/s}
  tele_cyl: {max_force: 5 kN, buckling_length: 2.5 m, max_velocity: 0.12 m/s}    # friction and inertia only
  column: {max_shaft_speed: 250 rpm, acceleration_time: 1 s}  # (chosen) the slew at the motor shaft
  slew_motor: {inlet_pressure: 130 bar}                       # the slew drive's working pressure
  lift_load: {load_cases: [8000 kg, 4000 kg]}
  slew_relief_a: {inlet_pressure: 130 bar}                    # the slew drive's working pressure
  slew_relief_b: {inlet_pressure: 130 bar}
optimize:                           # the pump for the whole machine: how much displacement and margin
  variables:
    displacement: {min: 35 cm^3/rev, max: 90 cm^3/rev}
    margin: {min: 12 bar, max: 30 bar}
  objective:                        # the pump's energy over the cycle, relative to the declared design's
    - {metric: pump_energy, normalise: nominal}
    # (chosen) and a tenth of its size (its flow at full stroke): above the size that keeps the lift's
    # speed the energy hardly moves, so of two pumps that use the same energy the smaller one
    - {metric: q_pump_shared, normalise: nominal, weight: 0.1}
  constraints:                      # (chosen) the lift keeps 40 mm/s with all four functions running
    v_lift_shared: {min: 0.04 m/s}
    p_pump_peak: {max: 240 bar}
  penalty: 10                       # (chosen) the declared pump is too small: a design that meets the
                                    # constraints may use more energy than it, so a violation costs more
  infeasible: graded                # and more the further it is outside: a direction to the feasible side
  tolerance: 1.0e-3
  max_evaluations: 100
  seed: 1

robustness:                         # (chosen) what differs from truck to truck and load to load
  seed: 1
  tolerances:
    lift_mass: {distribution: uniform, min: 4000 kg, max: 9000 kg}
    jib_mass: {distribution: uniform, min: 1500 kg, max: 3500 kg}
    fluid.bulk_modulus: {distribution: normal, mean: 1.2e9 Pa, sd: 0.15e9 Pa}
  limits:
    p_pump_peak: {max: 240 bar}     # below the main relief
    p_slew_peak: {max: 175 bar}     # the cross-port reliefs hold the slew drive
