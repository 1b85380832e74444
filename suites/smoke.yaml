# A few seconds of the suite machinery end to end (ctest suite_smoke): one scenario, two seeds,
# a baseline, a network setting, a fault window and a two-value sweep. 4 s is too short for the
# closed loop to converge (err_p 4.1 -> 0.65): the bounds hold the runs to what they measured,
# 1.25 x the worst of the 2 seeds rounded up (a re-convergence time at least 0.5 s, a delivery
# tolerance at least 0.01), like suites/robustness.yaml.
name: smoke
description: the suite runner end to end in a few seconds
scenarios: [../scenarios/paper-closed-loop.yaml]
seeds: [1, 2]
duration: 4
cases:
  - name: baseline
    expect:
      final_err_p_max: 0.83     # measured worst 0.658
      track_p_final_max: 1.5    # measured worst 1.13
  - name: latency-50ms
    set: {network.neighbor.latency: 0.05}
    expect:
      final_err_p_max: 1.1      # measured worst 0.842
  - name: partition-1s
    faults: [{kind: partition, from: 1.5, until: 2.5, groups: halves}]
    expect:
      final_err_p_max: 0.87     # measured worst 0.689
      reconverge_s_max: 0.5     # measured 0.01 on both seeds
  - name: loss-sweep
    sweep: {key: network.neighbor.loss, values: [0, 0.5]}
    expect:
      final_err_p_max: 0.9      # measured worst 0.713 (at 0.5)
      delivery_ratio_tol: 0.01  # measured worst 0.0037 (at 0.5)
