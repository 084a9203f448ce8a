# The offshore boom crane of Bak & Hansen (2013), exactly as ../shared/reference/crane.md fixes it.
# Values marked (ref) are the reference page's reconstruction; the others are the paper's.
name: crane
description: Boom crane with pressure-compensated DCV and counterbalance valve (paper Fig. 1-2)

fluid:
  bulk_modulus: 1.0e9 Pa          # (ref) effective, everywhere
  laminar_pressure_drop: 0.2 bar  # (ref) orifice law's laminar region

parameters:
  psi: {value: 3, doc: CBV pilot area ratio ψ (Table 2; design variable of section 5)}
  cv_bt: {value: 2.0e-6 m^3/s/Pa^0.5, doc: DCV return edge B→T flow coefficient (section 5)}
  mass: {value: 5000 kg, doc: mass of boom and load (section 2)}

components:
  supply: {type: supply, pressure: 210 bar}    # section 2, ring line
  tank: {type: tank, pressure: 0 bar}          # section 2
  dcv:
    type: directional_valve
    bandwidth: 30 rad/s            # Table 2
    damping: 0.8                   # Table 2
    flow_coefficient: 2.0e-6 m^3/s/Pa^0.5   # eq. 6, 100 l/min at p_0 (section 4)
    flow_coefficient_bt: $cv_bt
    compensator_pressure: 7 bar    # Table 2, p_0
    edges:
      PB: {overlap: 0.1}           # 10 % overlap (Table 2)
      PA: {overlap: 0.1}
      AT: {points: [[-0.02, 0], [0.10, 0.03], [1.0, 1.0]]}     # (ref) underlapped return edge
      BT: {points: [[-1.0, 1.0], [-0.10, 0.03], [0.02, 0]]}    # (ref) ξ_BT(y) = ξ_AT(-y)
  line_volume: {type: line, volume: 1.5 l}     # (ref) 3 m, 25 mm hose DCV B → CBV (one node as declared)
  cbv:
    type: counterbalance_valve
    pilot_ratio: $psi
    crack_pressure: 235 bar        # Table 2
    spring_stiffness: 300 bar      # Table 2
    flow_coefficient: 1.58e-6 m^3/s/Pa^0.5  # section 3.4: 16 bar at 120 l/min
    check_crack_pressure: 2 bar    # (ref)
    check_spring_stiffness: 1 bar  # (ref)
    check_flow_coefficient: 1.58e-6 m^3/s/Pa^0.5   # (ref) Table 2 gives none
  cylinder:
    type: cylinder
    piston_diameter: 125 mm        # Table 2, D_p
    rod_diameter: 80 mm            # Table 2, D_r
    stroke: 1 m                    # Table 1, h
    piston_dead_volume: 0.5 l      # (ref) end dead volume plus the flange-mounted CBV block
    rod_dead_volume: 1.8 l         # (ref) includes a 3 m, 25 mm hose
    static_friction: 580 N         # eq. 9, Ottestad (2012)
    pressure_friction: 0.02        # eq. 9, C_p
    friction_velocity: 0.005 m/s   # eq. 8, v_0
    end_stop_stiffness: 1.0e8 N/m  # (ref)
    end_stop_damping: 3.0e6 N*s/m  # (ref)
  boom:
    type: boom
    base_x: 0.70 m                 # (ref) joint B
    base_y: -0.98 m                # (ref) joint B
    rod_eye_distance: 2.0 m        # (ref) joint C on the boom axis
    min_length: 1.536 m            # Table 1, l_min
    cog_distance: 4 m              # section 2
    gyration_radius: 1.5 m         # (ref) k_G
    mass: $mass
    initial_stroke: 0 m
  reference:
    type: velocity_reference
    start_time: 1 s
    duration: 10 s                 # Table 1, Δt
    ramp_time: 1.5 s               # Table 1
    pause: 2 s                     # (ref)
    stroke: 1 m
  controller:
    type: controller
    kv_lift: 7.4 s/m               # Table 2, K_v1
    kv_lower: 4.3 s/m              # Table 2, K_v2
    kp: 0 1/m                      # feedforward only, as Fig. 11-13
    ki: 0 1/m/s

connections:
  supply_line: [supply.p, dcv.P]
  return_line: [tank.t, dcv.T]
  line: [dcv.B, line_volume.a]                        # p1
  cbv_port: [line_volume.b, cbv.valve]                # the hose's CBV end (= p1 unless resistance is on)
  piston_side: [cbv.load, cylinder.piston]            # p2
  rod_side: [dcv.A, cylinder.rod, cbv.pilot]          # p3, also the CBV pilot
  rod: [cylinder.mech, boom.mech]
  position: [cylinder.position, controller.position]
  v_ref: [reference.velocity, controller.velocity_ref]
  s_ref: [reference.position, controller.position_ref]
  u_ref: [controller.command, dcv.command]

initial:
  piston_side: hold                # the closed CBV holds the boom at rest at s = 0

inputs:
  u_ref: {net: u_ref, unit: "-"}   # measured valve command; without data the controller drives it

outputs:
  p1: {signal: line.p, unit: bar}
  p2: {signal: piston_side.p, unit: bar}
  p3: {signal: rod_side.p, unit: bar}
  s: {signal: rod.s, unit: m}

sizing:                            # design inputs of section 4 (Table 1, text)
  max_force: 195 kN                # F_max, load plus environmental loads (Table 1)
  efficiency: 0.9                  # η_hmc (Table 1)
  inlet_pressure: 180 bar          # p2 of eq. 1: 30 bar below supply
  return_pressure: 0 bar           # p3 of eq. 1: neglected
  buckling_safety: 4               # f_s (Table 1)
  youngs_modulus: 2.1e11 Pa        # E: Table 1 prints 2.1e9 Pa, a misprint for steel
  rod_side_margin: 20 bar          # p3 of eq. 25: anti-cavitation margin (10...20 bar)
  crack_factor: 1.3                # eq. 22
  valve_sizes: [25 l/min, 40 l/min, 60 l/min, 80 l/min, 100 l/min, 130 l/min, 160 l/min]  # catalogue (chosen)
  pilot_ratios: [1, 1.5, 2, 2.5, 3, 4, 5]                  # available CBVs (section 5.2)
  cbv_datasheet: {flow: 120 l/min, pressure_drop: 16 bar}  # section 3.4
  load_cases: [5000 kg, 3000 kg, 1500 kg]                  # Fig. 9

metrics:                           # section 5.3 as the reference page defines it
  t_end: 25 s
  oscillation:                     # O of eq. 30-31: p2 about its 0.5 Hz low-pass, over the lowering
    {kind: oscillation, signal: p2, window: [13 s, 23 s], filter_cutoff: 0.5 Hz, doc: "oscillation O (eq. 31)"}
  p2_ss_max:                       # steady p2 at constant-speed lowering (eq. 30)
    {kind: steady_max, signal: p2, window: [14.5 s, 21.5 s], filter_cutoff: 0.5 Hz, doc: max steady p2 (lowering)}
  p3_ss_max:
    {kind: steady_max, signal: p3, window: [14.5 s, 21.5 s], filter_cutoff: 0.5 Hz, doc: max steady p3 (lowering)}
  xi_cbv_mean:                     # ξ̄_cbv of eq. 33
    {kind: mean, signal: cbv.opening, window: [13 s, 23 s], doc: "mean CBV opening ξ̄_cbv (eq. 33)"}
  xi_cbv_ss_min:                   # least CBV opening at constant-speed lowering (1: held fully open)
    {kind: min, signal: cbv.opening, window: [14.5 s, 21.5 s], doc: least CBV opening (steady lowering)}

optimize:                          # section 5: the design problem (defaults; the CLI can override)
  variables:
    psi: {values: [1, 1.5, 2, 2.5, 3, 4, 5]}                 # available CBVs (section 5.2)
    cv_bt: {min: 0.5e-6 m^3/s/Pa^0.5, max: 2.0e-6 m^3/s/Pa^0.5}  # machinable return edge (5.2)
  load: mass                       # the circuit parameter that carries the load
  max_load: 5000 kg                # section 5.3
  min_load: 3000 kg                # a single run's minimum load (the load-range search lowers it)
  load_step: 500 kg                # (chosen) step of the load-range search of section 5.4
  objective:                       # eq. 32: O relative to the initial design's at the maximum load
    - {metric: oscillation, normalise: nominal}
  constraints:                     # implicit constraints (section 5.3)
    p3_ss_max: {max: 180 bar}      # DCV functionality
    p2_ss_max: {max: 250 bar}      # cylinder rating
  concepts:                        # Table 3, in its order; --concept all runs them all
    dcv:
      doc: CBV forced fully open, throttling with the DCV return edge (eq. 33)
      objective:                   # eq. 33: half O/O_nom, half the CBV's mean closing
        - {metric: oscillation, normalise: nominal, weight: 0.5}
        - {metric: xi_cbv_mean, target: 1, weight: 0.5}
      works:                       # (chosen) really the concept only if the CBV stays ≥ 95 % open
        cbv_forced_open: {metric: xi_cbv_ss_min, min: 0.95, doc: the CBV ≥ 95 % open at steady lowering}
    cbv+dcv:
      doc: throttling with the CBV and the DCV return edge (eq. 32)
      default: true                # what --concept means when not given
    classical:
      doc: "throttling with the CBV only: ψ varies, the return edge stays as declared (eq. 32)"
      fixed: [cv_bt]
  tolerance: 1.0e-3                # (chosen) Complex stops when best and worst e agree within this
  max_evaluations: 120             # (chosen) per optimisation
  seed: 1
  restarts: 1                      # (paper) one complex; 3 makes a local optimum unlikely (bench/)
  start: scan                      # (chosen) a coarse scan first; random: the paper's random complex

robustness:                        # hydro robustness: operational reliability (the paper's title)
  seed: 1
  tolerances:                      # all (chosen): what differs on a rig from the design values
    mass: {distribution: uniform, min: 1000 kg, max: 5000 kg}                 # the payloads of a 5 t crane
    fluid.bulk_modulus: {distribution: normal, mean: 1.0e9 Pa, sd: 0.15e9 Pa}  # air, hoses, temperature
    cylinder.static_friction: {distribution: uniform, min: 290 N, max: 870 N}  # ±50 % of Ottestad's 580 N
    cbv.crack_pressure: {distribution: normal, mean: 235 bar, sd: 5 bar}      # the valve's setting
  limits:
    oscillation: {max: 6700}       # (chosen) O above 5 % of the initial design's O_nom (bar²·s): it oscillates
    p3_ss_max: {max: 180 bar}      # the implicit constraint of section 5.3

calibration:                       # hydro calibrate: what is uncertain for a system engineer
  fit:
    fluid.bulk_modulus: {min: 0.3e9 Pa, max: 2.0e9 Pa}       # effective β: hoses, air (section 3.1)
    cylinder.static_friction: {min: 0 N, max: 20 kN}        # F_s of eq. 9: rarely on a datasheet
  starts: 2                        # (chosen) the declared values, and one random start
