# Teaching circuit: a flow source charging a closed volume. Analytic: p(t) = β·Q·t/V (eq. 7).
name: volume_charge
fluid: {bulk_modulus: 1.0e9 Pa}
components:
  pump: {type: flow_source, flow: 6 l/min}
  hose: {type: volume, volume: 1 l}
connections:
  node: [pump.out, hose.a]
outputs:
  p: {signal: node.p, unit: bar}
metrics: {t_end: 1 s}
