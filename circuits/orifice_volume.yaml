# Teaching circuit: a supply charging a volume through an orifice (eq. 4, 7).
# While p_S - p >> Δp_t: dp/dt = β/V · Cv·sqrt(p_S - p); the volume ends at p_S.
name: orifice_volume
fluid: {bulk_modulus: 1.0e9 Pa, laminar_pressure_drop: 0.2 bar}
components:
  supply: {type: supply, pressure: 100 bar}
  restrictor: {type: orifice, nominal_flow: 10 l/min, nominal_pressure_drop: 10 bar}   # eq. 6
  hose: {type: volume, volume: 2 l}
connections:
  inlet: [supply.p, restrictor.a]
  node: [restrictor.b, hose.a]
outputs:
  p: {signal: node.p, unit: bar}
metrics: {t_end: 2 s}
