# Section VI (sec:sim), Fig. 3: the decentralized observer (edge Riccati observers on the PE edges,
# lem:estimator_ij, and the distributed observer TH-dec) on the prescribed motion of the paper.
name: paper-decentralized
description: "sec:sim, Fig. 3: decentralized observer, prescribed motion, bearing noise 0.02"
dimension: 3
motion: prescribed
agents:
  - id: 1
    estimate: {p: [0, 1, 0], v: [0, 0, 0]}
    trajectory:   # p_1 = [r + r/2 sin(t/f), r + r/2 sin(t/f), 0], r = 2 sqrt(2), f = 1/(2 pi)
      - constant: [2.8284271247461903, 2.8284271247461903, 0]
      - sinusoid: {amplitude: [1.4142135623730951, 1.4142135623730951, 0], omega: 6.283185307179586, phase: 0}
  - id: 2
    estimate: {p: [2, 0, 1], v: [1, 0, 0]}
    trajectory:
      - constant: [0, 2.8284271247461903, 0]
  - id: 3
    estimate: {p: [0, -1, 1], v: [1, -1, 0]}
    trajectory:
      - constant: [0, 0, 0]
  - id: 4
    estimate: {p: [0, 0, 0], v: [0, 1, 0]}
    trajectory:
      - constant: [2.8284271247461903, 0, 0]
edges:   # the rows of H in sec:sim; relative estimates start at zero (not given in the paper)
  - [1, 2]
  - [2, 3]
  - [3, 4]
  - [1, 4]
leader: 1
pe_edges: [[1, 2], [1, 4]]   # "the bearings g14 and g12 are PE"
observer:
  kind: decentralized
  edge: {kappa: 10, M0: 100, Q: 10, S: 0.01}
  kappa_o1: 10
  kappa_o2: 5
sensing:
  rate: 100
  noise: {sigma: 0.02, enabled: true}
time_model: sampled
duration: 10
seed: 1
