# Section VI (sec:sim), Fig. 4: the distributed observer-based formation tracking controller
# (eq:control) with the decentralized observer of Fig. 3. The desired formation p*(t) is the motion
# of the observer examples; the vehicles start elsewhere (initial true states of sec:sim).
name: paper-closed-loop
description: "sec:sim, Fig. 4: decentralized observer and formation tracking controller"
dimension: 3
motion: controlled
agents:
  - id: 1
    initial: {p: [1, 0, 0], v: [0, 0, 1]}
    estimate: {p: [0, 1, 0], v: [0, 0, 0]}
    trajectory:   # p*_1 = [r + r/2 sin(t/f), r + r/2 sin(t/f), 0], r = 2 sqrt(2), f = 1/(2 pi)
      - constant: [2.8284271247461903, 2.8284271247461903, 0]
      - sinusoid: {amplitude: [1.4142135623730951, 1.4142135623730951, 0], omega: 6.283185307179586, phase: 0}
  - id: 2
    initial: {p: [-1, 1, 1], v: [1, -1, -1]}
    estimate: {p: [2, 0, 1], v: [1, 0, 0]}
    trajectory:
      - constant: [0, 2.8284271247461903, 0]
  - id: 3
    initial: {p: [0, 1, 0], v: [1, 0, 1]}
    estimate: {p: [0, -1, 1], v: [1, -1, 0]}
    trajectory:
      - constant: [0, 0, 0]
  - id: 4
    initial: {p: [0, 0, 0], v: [0, 0, 0]}
    estimate: {p: [0, 0, 0], v: [0, 1, 0]}
    trajectory:
      - constant: [2.8284271247461903, 0, 0]
edges:
  - [1, 2]
  - [2, 3]
  - [3, 4]
  - [1, 4]
leader: 1
pe_edges: [[1, 2], [1, 4]]   # PE on the desired formation
observer:
  kind: decentralized
  edge: {kappa: 10, M0: 100, Q: 10, S: 0.01}
  kappa_o1: 10
  kappa_o2: 5
controller: {kp: 5, kv: 2}
sensing:
  rate: 100
  noise: {sigma: 0.02, enabled: true}
time_model: sampled
duration: 10
seed: 1
