# A 3-D ring of 10 vehicles that is bearing persistently exciting (DefBPE) but never
# infinitesimally bearing rigid: a ring has m = n = 10 edges, so rank L_B <= 2m = 20 < dn - d - 1 = 26
# at every instant. Lemma 3 (lem:necessary) asks for at least d(n-1) - (d-1)m = 7 PE bearings.
# Base positions: radius 4 in the horizontal plane at angles 36 (i - 1) degrees, height +1 for odd i,
# -1 for even i (neighbours 3.2 apart). Desired motion: every vehicle turns on a circle of radius 1
# at 3 rad/s in the vertical plane through its base position and the ring's axis (4 and 5: the
# plane at their mean angle, 126 degrees), so that the relative positions turn around the edges
# and the bearings sweep cones (pe_level 0.16 to 0.26).
# Phases: 0 for 1, 3, 6, 8; pi for 2, 7 and the pair 4, 5; 3 pi/2 for 9, pi/2 for 10. Vehicles 4 and
# 5 move as a rigid pair (same circle plane and phase), so the bearing (4, 5) is constant; the other
# 9 bearings are PE. bpe_level 0.05. Neighbours never come closer than 2.4 (accelerations 9).
# The closed loop is only locally stable (Proposition 1): the vehicles start 0.3 to 0.8 m from the
# desired initial positions, their estimates 0.5 to 0.8 m from the truth, and each edge observer
# starts from the difference of its two vehicles' initial estimates. The edge observer gain is
# kappa = 1 (the theorems ask for kappa >= 1/2): the paper's kappa = 10 amplifies the bearing noise
# along the ring (with noise on: transients up to 8 m, final errors about 0.65 m instead of 0.1 m).
name: ring10-bpe
description: "3-D ring of 10 vehicles, BPE but not IBR, decentralized observer and controller"
dimension: 3
motion: controlled
agents:
  - id: 1
    initial: {p: [5.3, -0.2, 1.1], v: [0.1409, -0.1111, 2.9175]}
    estimate: {p: [5.396, -0.5138, 1.4893], v: [0.3162, 0.1277, 2.8706]}
    trajectory:   # leader
      - circle: {center: [4, 0, 1], radius: 1, omega: 3, phase: 0, axis1: [1, 0, 0], axis2: [0, 0, 1]}
  - id: 2
    initial: {p: [1.8016, 1.8217, -1.031], v: [0.1207, 0.2033, -2.9118]}
    estimate: {p: [2.0896, 1.4341, -0.4264], v: [0.2052, 0.3344, -3.0869]}
    trajectory:
      - circle: {center: [3.2361, 2.3511, -1], radius: 1, omega: 3, phase: 3.141592653589793, axis1: [0.8090041097513163, 0.5878029860467536, 0], axis2: [0, 0, 1]}
  - id: 3
    initial: {p: [2.1145, 4.5436, 1.1672], v: [0.2664, 0.0057, 2.92]}
    estimate: {p: [1.8221, 5.0046, 0.9674], v: [0.0633, 0.0208, 2.8165]}
    trajectory:
      - circle: {center: [1.2361, 3.8042, 1], radius: 1, omega: 3, phase: 0, axis1: [0.30898884415916883, 0.9510656623941277, 0], axis2: [0, 0, 1]}
  - id: 4
    initial: {p: [-0.7959, 3.0091, -0.3531], v: [0.1531, -0.1805, -2.978]}
    estimate: {p: [-1.0675, 3.2082, 0.0531], v: [0.1863, -0.0009, -2.7419]}
    trajectory:   # moves with vehicle 5: the bearing (4, 5) is constant
      - circle: {center: [-1.2361, 3.8042, -1], radius: 1, omega: 3, phase: 3.141592653589793, axis1: [-0.5878029860467536, 0.8090041097513163, 0], axis2: [0, 0, 1]}
  - id: 5
    initial: {p: [-2.0251, 1.5936, 0.633], v: [-0.0645, -0.2202, -2.8577]}
    estimate: {p: [-2.3216, 0.8561, 0.6721], v: [0.0905, -0.2602, -2.9613]}
    trajectory:   # moves with vehicle 4
      - circle: {center: [-3.2361, 2.3511, 1], radius: 1, omega: 3, phase: 3.141592653589793, axis1: [-0.5878029860467536, 0.8090041097513163, 0], axis2: [0, 0, 1]}
  - id: 6
    initial: {p: [-4.5937, 0.1783, -0.7205], v: [-0.0475, 0.1518, 2.7762]}
    estimate: {p: [-4.4524, -0.3475, -0.833], v: [-0.0468, 0.1121, 3.0575]}
    trajectory:
      - circle: {center: [-4, 0, -1], radius: 1, omega: 3, phase: 0, axis1: [-1, 0, 0], axis2: [0, 0, 1]}
  - id: 7
    initial: {p: [-2.5278, -1.8549, 1.5298], v: [-0.131, 0.1463, -2.9539]}
    estimate: {p: [-2.8921, -2.099, 1.294], v: [-0.2966, 0.3432, -2.9187]}
    trajectory:
      - circle: {center: [-3.2361, -2.3511, 1], radius: 1, omega: 3, phase: 3.141592653589793, axis1: [-0.8090041097513163, -0.5878029860467536, 0], axis2: [0, 0, 1]}
  - id: 8
    initial: {p: [-1.5391, -4.5919, -0.2586], v: [0.0072, 0.2599, 2.9248]}
    estimate: {p: [-1.064, -4.224, -0.4729], v: [-0.2171, 0.2684, 2.7849]}
    trajectory:
      - circle: {center: [-1.2361, -3.8042, -1], radius: 1, omega: 3, phase: 0, axis1: [-0.30898884415916883, -0.9510656623941277, 0], axis2: [0, 0, 1]}
  - id: 9
    initial: {p: [1.1203, -3.345, -0.2708], v: [1.1415, -2.9547, -0.052]}
    estimate: {p: [1.4379, -3.8565, -0.5908], v: [1.1006, -2.7463, -0.0171]}
    trajectory:
      - circle: {center: [1.2361, -3.8042, 1], radius: 1, omega: 3, phase: 4.71238898038469, axis1: [0.30898884415916883, -0.9510656623941277, 0], axis2: [0, 0, 1]}
  - id: 10
    initial: {p: [3.0521, -1.6357, -0.2782], v: [-2.1973, 1.7861, -0.1397]}
    estimate: {p: [2.4445, -1.6076, -0.3935], v: [-2.3781, 1.9483, -0.1975]}
    trajectory:
      - circle: {center: [3.2361, -2.3511, -1], radius: 1, omega: 3, phase: 1.5707963267948966, axis1: [0.8090041097513163, -0.5878029860467536, 0], axis2: [0, 0, 1]}
edges:
  - {edge: [1, 2], estimate: {pbar: [3.3064, -1.9479, 1.9157], vbar: [0.1109, -0.2066, 5.9575]}}
  - {edge: [2, 3], estimate: {pbar: [0.2675, -3.5706, -1.3939], vbar: [0.1419, 0.3136, -5.9033]}}
  - {edge: [3, 4], estimate: {pbar: [2.8896, 1.7964, 0.9143], vbar: [-0.123, 0.0217, 5.5583]}}
  - {edge: [4, 5], estimate: {pbar: [1.254, 2.3521, -0.619], vbar: [0.0958, 0.2593, 0.2195]}}
  - {edge: [5, 6], estimate: {pbar: [2.1309, 1.2036, 1.5051], vbar: [0.1374, -0.3723, -6.0189]}}
  - {edge: [6, 7], estimate: {pbar: [-1.5604, 1.7515, -2.127], vbar: [0.2498, -0.2311, 5.9762]}}
  - {edge: [7, 8], estimate: {pbar: [-1.8281, 2.125, 1.7669], vbar: [-0.0795, 0.0748, -5.7036]}}
  - {edge: [8, 9], estimate: {pbar: [-2.5019, -0.3675, 0.1179], vbar: [-1.3177, 3.0147, 2.802]}}
  - {edge: [9, 10], estimate: {pbar: [-1.0067, -2.2488, -0.1973], vbar: [3.4787, -4.6946, 0.1804]}}
  - {edge: [10, 1], estimate: {pbar: [-2.9514, -1.0938, -1.8828], vbar: [-2.6942, 1.8206, -3.0681]}}
leader: 1
pe_edges: auto   # finds the 9 edges whose ends move differently (all but (4, 5))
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
