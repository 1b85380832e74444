# Section VI (sec:sim), Fig. 2: the centralized Riccati observer (thm:centralize) on the prescribed
# motion of the paper, with noisy bearings. r = 2 sqrt(2), f = 1/(2 pi), so sin(t/f) = sin(2 pi t).
name: paper-centralized
description: "sec:sim, Fig. 2: centralized observer, prescribed motion, bearing noise 0.02"
dimension: 3
motion: prescribed
agents:
  - id: 1
    estimate: {p: [0, 1, 0], v: [0, 0, 0]}
    trajectory:   # p_1 = [r + r/2 sin(t/f), r + r/2 sin(t/f), 0]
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
edges:   # the rows of H in sec:sim
  - [1, 2]
  - [2, 3]
  - [3, 4]
  - [1, 4]
leader: 1
pe_edges: auto   # the analysis finds g12 and g14 PE, g23 and g34 constant, as the paper says
observer:
  kind: centralized
  centralized: {kappa: 10, M0: 1, Q: 10, S: 0.01}
sensing:
  rate: 100
  noise: {sigma: 0.02, enabled: true}
time_model: sampled
duration: 10
seed: 1
