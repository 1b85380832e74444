# A planar formation of 6 vehicles: a hexagon of radius 3 with the chord (1, 4). With n = 6 and
# m = 7, Lemma 3 (lem:necessary) asks for at least d(n-1) - (d-1)m = 3 PE bearings. Vehicles 1
# (the leader), 3 and 4 move; 2, 5 and 6 hold their place, so the bearing (5, 6) is constant and the
# other six are PE. In 2-D, rank L_B <= m = 7 < 2n - 3 = 9: the hexagon is never infinitesimally
# bearing rigid; its motion makes it BPE. Each vehicle moves at most 1 from its base position, so
# neighbours (3 apart) never come closer than 1.2.
name: hexagon2d
description: "2-D hexagon of 6 vehicles, 3 moving, decentralized observer and controller"
dimension: 2
motion: controlled
agents:
  - id: 1
    initial: {p: [4.3, -0.2], v: [0, 0]}
    estimate: {p: [4, 0], v: [0, 0]}
    trajectory:
      - circle: {center: [3, 0], radius: 1, omega: 4, phase: 0}
  - id: 2
    initial: {p: [1.3, 2.8981], v: [0, 0]}
    estimate: {p: [1.5, 2.5981], v: [0, 0]}
    trajectory:
      - constant: [1.5, 2.5981]
  - id: 3
    initial: {p: [-1.2434, 3.5961], v: [0, 0]}
    estimate: {p: [-1.4434, 3.3961], v: [0, 0]}
    trajectory:
      - circle: {center: [-1.5, 2.5981], radius: 0.8, omega: -5, phase: 1.5}
  - id: 4
    initial: {p: [-3.3, 0.1], v: [0, 0]}
    estimate: {p: [-3, 0], v: [0, 0]}
    trajectory:
      - constant: [-3, 0]
      - sinusoid: {amplitude: [0.7, 0.7], omega: 6, phase: 0}
  - id: 5
    initial: {p: [-1.4, -2.8981], v: [0, 0]}
    estimate: {p: [-1.5, -2.5981], v: [0, 0]}
    trajectory:
      - constant: [-1.5, -2.5981]
  - id: 6
    initial: {p: [1.7, -2.5981], v: [0, 0]}
    estimate: {p: [1.5, -2.5981], v: [0, 0]}
    trajectory:
      - constant: [1.5, -2.5981]
edges:
  - [1, 2]
  - [2, 3]
  - [3, 4]
  - [4, 5]
  - [5, 6]
  - [6, 1]
  - [1, 4]
leader: 1
pe_edges: auto   # finds the six edges with a moving end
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
