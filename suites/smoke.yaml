# A few seconds of the suite machinery end to end (ctest suite_smoke): one scenario, two seeds,
# a baseline, a network setting, a fault window and a two-value sweep. Bounds are loose on purpose:
# this checks that runs are built, judged and reported, not the observer (suites/robustness.yaml).
name: smoke
description: the suite runner end to end in a few seconds
scenarios: [../scenarios/paper-closed-loop.yaml]
seeds: [1, 2]
duration: 4
cases:
  - name: baseline
    expect: {final_err_p_max: 1.0, track_p_final_max: 1.5}
  - name: latency-50ms
    set: {network.neighbor.latency: 0.05}
    expect: {final_err_p_max: 1.0}
  - name: partition-1s
    faults: [{kind: partition, from: 1.5, until: 2.5, groups: halves}]
    expect: {final_err_p_max: 1.0, reconverge_s_max: 1.5}
  - name: loss-sweep
    sweep: {key: network.neighbor.loss, values: [0, 0.5]}
    expect: {final_err_p_max: 1.0, delivery_ratio_tol: 0.05}
