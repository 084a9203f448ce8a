# The seal-friction bench of tests/data/seal_friction/ (real measurements, CC0): a small
# cylinder with an O-ring piston seal; its chamber is held at the measured pressure while a drive
# moves the rod as measured, and the rod force is compared. Declared friction: static only
# (eq. 8-9 with C_p = 0), which is what a datasheet usually gives.
name: seal_friction
description: O-ring seal friction bench, chamber pressure and rod motion imposed from the data
fluid: {bulk_modulus: 1.0e9 Pa}       # irrelevant here: the chamber pressure is imposed

components:
  chamber: {type: pressure_source}     # p from the data
  ambient: {type: tank}                # rod side open to the atmosphere (0 bar gauge)
  cylinder:
    type: cylinder
    piston_diameter: 25 mm             # data README: bore ≈ 25 mm, A ≈ 4.9e-4 m²
    rod_diameter: 8 mm                 # (chosen) no effect: the rod side is at 0 bar
    stroke: 100 mm                     # (chosen) beyond the ~40 mm travel: no end stop is reached
    piston_dead_volume: 0.01 l         # (chosen) no effect: the pressure is imposed
    rod_dead_volume: 0.01 l
    static_friction: 5 N               # declared: static friction only (the fit's start)
    friction_velocity: 1 mm/s          # v_0 of eq. 8 (the fit's start)
    transition: tanh                   # a seal's friction turns smoothly through zero speed (eq. 8's
                                       # ramp is the paper's numerical device): leave-one-out on the
                                       # four O-ring records 1.240 N against the ramp's 1.367 when chosen
                                       # (docs/explanation/calibration-study.md)
  drive:
    type: motion_source
    orientation: -1                    # the laser's s grows as the rod goes in (F − p·A > 0 then)
    offset: 60 mm                      # (chosen) the rod stroke at s = 0: mid-stroke

connections:
  piston_side: [chamber.out, cylinder.piston]
  rod_side: [ambient.t, cylinder.rod]
  rod: [cylinder.mech, drive.mech]
  s_meas: [drive.position]
  v_meas: [drive.velocity]
  p_meas: [chamber.value]

inputs:
  s: {net: s_meas, unit: mm}
  v: {net: v_meas, unit: mm/s, derivative_of: s}   # the rod speed, differentiated from s
  p: {net: p_meas, unit: bar}

outputs:
  F: {signal: cylinder.force, unit: N}

calibration:
  fit:
    cylinder.static_friction: {min: 0 N, max: 50 N}
    cylinder.piston_diameter: {min: 24 mm, max: 26 mm}      # the README's "≈ 25 mm"
    cylinder.friction_velocity: {min: 0.1 mm/s, max: 10 mm/s}

metrics: {t_end: 10 s}
