# A planar formation of 6 vehicles: a hexagon of radius 3 (neighbours 3 apart) with the chord
# (1, 4). With n = 6 and m = 7, Lemma 3 (lem:necessary) asks for at least d(n-1) - (d-1)m = 3 PE
# bearings. In 2-D, rank L_B <= m = 7 < 2n - 3 = 9: the hexagon is never infinitesimally bearing
# rigid; its motion makes it BPE.
# Desired motion: every vehicle turns on a circle of radius 0.75 around its hexagon vertex at
# 3 rad/s. Vehicles 1 and 3 are in phase 0, 2 and 4 in phase pi, so along the edges (1,2), (2,3),
# (3,4) the relative position turns on a circle of radius 1.5 (the bearing swings +-30 degrees,
# pe_level 0.12); 5 and 6 share the phase pi/2, so they move as a rigid pair and the bearing (5, 6)
# is constant, while (4, 5), (6, 1) and the chord (1, 4) are PE (pe_level 0.06, 0.06, 0.03).
# bpe_level 0.03. Neighbours never come closer than 1.5.
# The closed loop is only locally stable (Proposition 1): the vehicles start 0.3 to 0.8 m from the
# desired initial positions, their estimates 0.5 to 0.8 m from the truth, and each edge observer
# starts from the difference of its two vehicles' initial estimates. The edge observer gain is
# kappa = 1 (the theorems ask for kappa >= 1/2): the paper's kappa = 10 amplifies the bearing noise
# along the chains of edges from the leader (with noise on: transients up to 13 m, final errors
# about 0.4 m instead of 0.13 m).
name: hexagon2d
description: "2-D hexagon of 6 vehicles, BPE but not IBR, decentralized observer and controller"
dimension: 2
motion: controlled
agents:
  - id: 1
    initial: {p: [4.05, -0.2], v: [-0.2578, 2.2122]}
    estimate: {p: [4.4291, -0.5611], v: [-0.3923, 1.9629]}
    trajectory:   # leader
      - circle: {center: [3, 0], radius: 0.75, omega: 3, phase: 0}
  - id: 2
    initial: {p: [0.3521, 2.2937], v: [0.2309, -2.1517]}
    estimate: {p: [0.4797, 2.9], v: [0.4731, -2.2065]}
    trajectory:
      - circle: {center: [1.5, 2.5981], radius: 0.75, omega: 3, phase: 3.141592653589793}
  - id: 3
    initial: {p: [-0.1889, 2.6446], v: [-0.0899, 2.5193]}
    estimate: {p: [-0.6384, 2.1858], v: [-0.1529, 2.2467]}
    trajectory:
      - circle: {center: [-1.5, 2.5981], radius: 0.75, omega: 3, phase: 0}
  - id: 4
    initial: {p: [-3.688, 0.6274], v: [-0.2813, -2.2014]}
    estimate: {p: [-4.1909, 1.0659], v: [-0.4492, -2.285]}
    trajectory:
      - circle: {center: [-3, 0], radius: 0.75, omega: 3, phase: 3.141592653589793}
  - id: 5
    initial: {p: [-1.1462, -2.4341], v: [-2.3008, -0.2217]}
    estimate: {p: [-1.7488, -2.7867], v: [-2.185, -0.373]}
    trajectory:   # moves with vehicle 6: the bearing (5, 6) is constant
      - circle: {center: [-1.5, -2.5981], radius: 0.75, omega: 3, phase: 1.5707963267948966}
  - id: 6
    initial: {p: [1.943, -1.2333], v: [-2.1581, -0.2775]}
    estimate: {p: [2.662, -1.5775], v: [-2.0962, -0.4656]}
    trajectory:   # moves with vehicle 5
      - circle: {center: [1.5, -2.5981], radius: 0.75, omega: 3, phase: 1.5707963267948966}
edges:
  - {edge: [1, 2], estimate: {pbar: [3.9494, -3.4611], vbar: [-0.8654, 4.1693]}}
  - {edge: [2, 3], estimate: {pbar: [1.1181, 0.7143], vbar: [0.626, -4.4531]}}
  - {edge: [3, 4], estimate: {pbar: [3.5525, 1.1198], vbar: [0.2963, 4.5317]}}
  - {edge: [4, 5], estimate: {pbar: [-2.4421, 3.8526], vbar: [1.7358, -1.9119]}}
  - {edge: [5, 6], estimate: {pbar: [-4.4108, -1.2092], vbar: [-0.0888, 0.0926]}}
  - {edge: [6, 1], estimate: {pbar: [-1.767, -1.0164], vbar: [-1.7039, -2.4285]}}
  - {edge: [1, 4], estimate: {pbar: [8.62, -1.627], vbar: [0.0569, 4.2479]}}
leader: 1
pe_edges: auto   # finds the six edges whose ends move differently (all but (5, 6))
observer:
  kind: decentralized
  edge: {kappa: 1, M0: 100, Q: 10, S: 0.01}
  kappa_o1: 10
  kappa_o2: 5
controller: {kp: 5, kv: 2}
sensing:
  rate: 100
  noise: {sigma: 0.02, enabled: true}
time_model: sampled
duration: 20
seed: 1
