# A 3-D ring of 10 vehicles that is bearing persistently exciting (DefBPE) but never
# infinitesimally bearing rigid: a ring has m = n = 10 edges, so rank L_B <= 2m = 20 < dn - d - 1 = 26
# at every instant. Lemma 3 (lem:necessary) asks for at least d(n-1) - (d-1)m = 7 PE bearings.
# Vehicles 4-5 and 7-8 move as rigid pairs, so the bearings (4, 5) and (7, 8) stay constant; every
# other vehicle has its own motion, which makes the other 8 bearings PE. With the two constant
# bearings not parallel, the ring is BPE.
# Base positions: radius 4 in the horizontal plane at angles 36 (i - 1) degrees, height +1 for odd i,
# -1 for even i (neighbours 3.2 apart). Each vehicle moves at most 1 from its base position, at 4 to
# 6.5 rad/s (accelerations below 30), so neighbours never come closer than 1.2.
name: ring10-bpe
description: "3-D ring of 10 vehicles, BPE but not IBR, decentralized observer and controller"
dimension: 3
motion: controlled
agents:
  - id: 1
    initial: {p: [5.3, -0.2, 1.1], v: [0, 0, 0]}
    estimate: {p: [5, 0, 1], v: [0, 0, 0]}
    trajectory:
      - circle: {center: [4, 0, 1], radius: 1, omega: 4, phase: 0, axis1: [1, 0, 0], axis2: [0, 0, 1]}
  - id: 2
    initial: {p: [3.0361, 2.135, 0.1093], v: [0, 0, 0]}
    estimate: {p: [3.2361, 1.935, -0.0907], v: [0, 0, 0]}
    trajectory:
      - circle: {center: [3.2361, 2.3511, -1], radius: 1, omega: 4.4, phase: 2, axis1: [0, 1, 0], axis2: [0, 0, 1]}
  - id: 3
    initial: {p: [1.3361, 4.6445, 1.6415], v: [0, 0, 0]}
    estimate: {p: [1.2361, 4.3445, 1.8415], v: [0, 0, 0]}
    trajectory:
      - circle: {center: [1.2361, 3.8042, 1], radius: 1, omega: 6, phase: 1, axis1: [0, 1, 0], axis2: [0, 0, 1]}
  - id: 4
    initial: {p: [-1.5361, 3.9042, -0.9], v: [0, 0, 0]}
    estimate: {p: [-1.2361, 3.8042, -1], v: [0, 0, 0]}
    trajectory:
      - constant: [-1.2361, 3.8042, -1]
      - sinusoid: {amplitude: [0.6, 0.6, 0.6], omega: 5, phase: 0}
  - id: 5
    initial: {p: [-3.0361, 2.0511, 1], v: [0, 0, 0]}
    estimate: {p: [-3.2361, 2.3511, 1], v: [0, 0, 0]}
    trajectory:   # moves with vehicle 4
      - constant: [-3.2361, 2.3511, 1]
      - sinusoid: {amplitude: [0.6, 0.6, 0.6], omega: 5, phase: 0}
  - id: 6
    initial: {p: [-3.1224, 0.6794, -1.3], v: [0, 0, 0]}
    estimate: {p: [-3.1224, 0.4794, -1], v: [0, 0, 0]}
    trajectory:
      - circle: {center: [-4, 0, -1], radius: 1, omega: -4.8, phase: 0.5, axis1: [1, 0, 0], axis2: [0, 1, 0]}
  - id: 7
    initial: {p: [-3.1359, -2.6174, 1.9274], v: [0, 0, 0]}
    estimate: {p: [-3.4359, -2.6174, 1.7274], v: [0, 0, 0]}
    trajectory:
      - circle: {center: [-3.2361, -2.3511, 1], radius: 0.8, omega: 5.6, phase: 2, axis1: [0.6, 0.8, 0], axis2: [0, 0, 1]}
  - id: 8
    initial: {p: [-1.5359, -4.2705, -0.4726], v: [0, 0, 0]}
    estimate: {p: [-1.4359, -4.0705, -0.2726], v: [0, 0, 0]}
    trajectory:   # moves with vehicle 7
      - circle: {center: [-1.2361, -3.8042, -1], radius: 0.8, omega: 5.6, phase: 2, axis1: [0.6, 0.8, 0], axis2: [0, 0, 1]}
  - id: 9
    initial: {p: [1.4361, -3.4678, 1.4773], v: [0, 0, 0]}
    estimate: {p: [1.2361, -3.5678, 1.1773], v: [0, 0, 0]}
    trajectory:
      - constant: [1.2361, -3.8042, 1]
      - sinusoid: {amplitude: [0, 0.8, 0.6], omega: 6.5, phase: 0.3}
  - id: 10
    initial: {p: [3.7635, -2.5967, -1.5161], v: [0, 0, 0]}
    estimate: {p: [3.9635, -2.8967, -1.4161], v: [0, 0, 0]}
    trajectory:
      - circle: {center: [3.2361, -2.3511, -1], radius: 1, omega: 5.2, phase: 2, axis1: [0, 0, 1], axis2: [0.8, -0.6, 0]}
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
pe_edges: auto   # finds the 8 edges between vehicles that move differently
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
