# A press: a fixed-displacement pump charges an accumulator and drives a cylinder against a
# workpiece (a spring); the relief valve sets the pressure. Finally all the pump's flow goes
# over the relief, so p is the relief's pressure at that flow, and the press force p·A_p holds
# the workpiece compressed by p·A_p / k.
name: press
description: Press with a pump, a relief valve and an accumulator (teaching circuit)
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  tank: {type: tank}
  pump: {type: pump, displacement: 20 cm^3/rev, speed: 1500 rpm, volumetric_efficiency: 0.95,
         hydromechanical_efficiency: 0.9}
  relief: {type: relief_valve, crack_pressure: 150 bar, spring_stiffness: 10 bar, nominal_flow: 60 l/min,
           nominal_pressure_drop: 160 bar}
  accumulator: {type: accumulator, gas_volume: 2 l, precharge_pressure: 60 bar}
  line: {type: volume, volume: 1 l}
  cylinder:
    type: cylinder
    piston_diameter: 100 mm
    rod_diameter: 56 mm
    stroke: 200 mm
    piston_dead_volume: 0.2 l
    rod_dead_volume: 0.2 l
    static_friction: 500 N
  platen: {type: mass, mass: 300 kg, incline: 0 deg}
  workpiece: {type: spring, stiffness: 2.0e7 N/m}
connections:
  suction: [tank.t, pump.inlet, relief.T, cylinder.rod]
  pressure_line: [pump.outlet, relief.P, accumulator.a, line.a, cylinder.piston]
  ram: [cylinder.mech, platen.mech, workpiece.mech]
outputs:
  p: {signal: pressure_line.p, unit: bar}
  s: {signal: ram.s, unit: mm}
  relief_flow: {signal: relief.flow, unit: l/min}
metrics:
  t_end: 20 s
  p_final: {kind: final, signal: p, window: [19 s, 20 s], doc: final pressure}
  s_final: {kind: final, signal: s, window: [19 s, 20 s], doc: final ram position}
  p_peak: {kind: max, signal: p, window: [0 s, 20 s], doc: peak pressure}
