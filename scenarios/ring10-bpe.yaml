# A 3-D ring of 10 vehicles that is bearing persistently exciting (DefBPE) but never
# infinitesimally bearing rigid: a ring has m = n = 10 edges, so rank L_B <= 2m = 20 < dn - d - 1 = 26
# at every instant. Lemma 3 (lem:necessary) asks for at least d(n-1) - (d-1)m = 7 PE bearings.
# Vehicles 1-2, 4-5 and 7-8 move as rigid pairs (their bearings stay constant); every other vehicle
# has its own motion, which makes the other 7 bearings PE. The three constant bearings are not
# coplanar (the ring alternates in height), so the formation is BPE.
# Base positions: radius 4 in the horizontal plane at angles 36 (i - 1) degrees, height +0.75 for
# odd i, -0.75 for even i. Every motion term has amplitude <= 0.5, so neighbours stay > 1.4 apart.
name: ring10-bpe
description: "3-D ring of 10 vehicles, BPE but not IBR, decentralized observer and controller"
dimension: 3
motion: controlled
agents:
  - id: 1
    initial: {p: [4.8, -0.2, 0.85], v: [0, 0, 0]}
    estimate: {p: [4, 0, 0.75], v: [0, 0, 0]}
    trajectory:
      - circle: {center: [4, 0, 0.75], radius: 0.5, omega: 1.0, phase: 0, axis1: [1, 0, 0], axis2: [0, 0, 1]}
  - id: 2
    initial: {p: [3.5361, 2.5511, -0.55], v: [0, 0, 0]}
    estimate: {p: [3.2361, 2.3511, -0.75], v: [0, 0, 0]}
    trajectory:   # moves with vehicle 1
      - circle: {center: [3.2361, 2.3511, -0.75], radius: 0.5, omega: 1.0, phase: 0, axis1: [1, 0, 0], axis2: [0, 0, 1]}
  - id: 3
    initial: {p: [1.3361, 4.3744, 0.9707], v: [0, 0, 0]}
    estimate: {p: [1.2361, 3.8042, 0.75], v: [0, 0, 0]}
    trajectory:
      - circle: {center: [1.2361, 3.8042, 0.75], radius: 0.5, omega: 1.5, phase: 1, axis1: [0, 1, 0], axis2: [0, 0, 1]}
  - id: 4
    initial: {p: [-1.5361, 3.9042, -0.65], v: [0, 0, 0]}
    estimate: {p: [-1.2361, 3.8042, -0.75], v: [0, 0, 0]}
    trajectory:
      - constant: [-1.2361, 3.8042, -0.75]
      - sinusoid: {amplitude: [0.3, 0.3, 0.3], omega: 2.0, phase: 0}
  - id: 5
    initial: {p: [-3.0361, 2.0511, 0.75], v: [0, 0, 0]}
    estimate: {p: [-3.2361, 2.3511, 0.75], v: [0, 0, 0]}
    trajectory:   # moves with vehicle 4
      - constant: [-3.2361, 2.3511, 0.75]
      - sinusoid: {amplitude: [0.3, 0.3, 0.3], omega: 2.0, phase: 0}
  - id: 6
    initial: {p: [-3.5612, 0.4397, -1.05], v: [0, 0, 0]}
    estimate: {p: [-4, 0, -0.75], v: [0, 0, 0]}
    trajectory:
      - circle: {center: [-4, 0, -0.75], radius: 0.5, omega: -1.2, phase: 0.5, axis1: [1, 0, 0], axis2: [0, 1, 0]}
  - id: 7
    initial: {p: [-3.036, -2.4843, 1.3137], v: [0, 0, 0]}
    estimate: {p: [-3.2361, -2.3511, 0.75], v: [0, 0, 0]}
    trajectory:
      - circle: {center: [-3.2361, -2.3511, 0.75], radius: 0.4, omega: 1.8, phase: 2, axis1: [0.6, 0.8, 0], axis2: [0, 0, 1]}
  - id: 8
    initial: {p: [-1.436, -4.1374, -0.5863], v: [0, 0, 0]}
    estimate: {p: [-1.2361, -3.8042, -0.75], v: [0, 0, 0]}
    trajectory:   # moves with vehicle 7
      - circle: {center: [-1.2361, -3.8042, -0.75], radius: 0.4, omega: 1.8, phase: 2, axis1: [0.6, 0.8, 0], axis2: [0, 0, 1]}
  - id: 9
    initial: {p: [1.4361, -3.586, 1.1387], v: [0, 0, 0]}
    estimate: {p: [1.2361, -3.8042, 0.75], v: [0, 0, 0]}
    trajectory:
      - constant: [1.2361, -3.8042, 0.75]
      - sinusoid: {amplitude: [0, 0.4, 0.3], omega: 2.5, phase: 0.3}
  - id: 10
    initial: {p: [3.3998, -2.3239, -1.0581], v: [0, 0, 0]}
    estimate: {p: [3.2361, -2.3511, -0.75], v: [0, 0, 0]}
    trajectory:
      - circle: {center: [3.2361, -2.3511, -0.75], radius: 0.5, omega: 1.3, phase: 2, axis1: [0, 0, 1], axis2: [0.8, -0.6, 0]}
edges:
  - [1, 2]
  - [2, 3]
  - [3, 4]
  - [4, 5]
  - [5, 6]
  - [6, 7]
  - [7, 8]
  - [8, 9]
  - [9, 10]
  - [10, 1]
leader: 1
pe_edges: auto   # finds the 7 edges between vehicles that move differently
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
duration: 20
seed: 1
