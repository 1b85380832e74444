# The robustness suite: network and process faults on the paper's closed loop (4 vehicles,
# scenarios/paper-closed-loop.yaml) and on the 10-vehicle ring (scenarios/ring10-bpe.yaml), seeds
# 1-5, 16 s. Both formations have converged to their noise floor (err_p about 0.1-0.2) by 8 s, so
# the fault windows start at 8 s and leave 5-8 s to re-converge. What each case shows, and the
# table this suite gave: docs/robustness.md. Format: suites/README.md.
#
# Every bound was set from the figures this suite MEASURED in sim mode (the runtime of the
# commit that added this file), over the 5 seeds: a bound is 1.25 x the worst seed, rounded up
# to 2 significant digits (a re-convergence time at least 0.5 s, and at most the time left after
# the window: a bound at the time left means "re-converges before the end"); a delivery
# tolerance is 1.5 x the worst |measured - configured|, at least 0.01. Each bound says "measured
# worst W" next to it. Where the observer does not cope (it diverges, or never re-converges on
# any seed) the case is marked expect_fail with the bound a working observer would meet, and the
# measured figure says by how much it misses. Where the seeds disagree (some re-converge, some
# not) the error figures are bounded instead and the re-convergence times are listed in a
# comment. The two real-time-only cases were measured with --mode realtime.
name: robustness
description: network and process faults on the paper's closed loop and the 10-vehicle ring
scenarios: [../scenarios/paper-closed-loop.yaml, ../scenarios/ring10-bpe.yaml]
seeds: [1, 2, 3, 4, 5]
mode: sim
duration: 16
reconverge_factor: 1.5
cases:
  - name: baseline
    description: no fault; the floor every other case is compared with
    expect:
      final_err_p_max: 0.24     # measured worst 0.187 (paper), 0.185 (ring)
      rms_err_p_max: 0.17       # measured worst 0.133
      track_p_final_max: 0.2    # measured worst 0.155
    per_scenario:
      ring10-bpe:
        expect:
          final_err_p_max: 0.24   # measured worst 0.185
          rms_err_p_max: 0.22     # measured worst 0.173
          track_p_final_max: 0.27 # measured worst 0.209

  # ---- loss on every neighbour link, 8-11 s -------------------------------------------------
  - name: loss-10
    faults: [{kind: loss, p: 0.1, from: 8, until: 11}]
    expect:
      reconverge_s_max: 0.5     # measured 0 on every seed (paper)
      delivery_ratio_tol: 0.025 # measured worst |0.9 - delivered| 0.0167
      final_err_p_max: 0.24     # measured worst 0.187
    per_scenario:
      ring10-bpe:
        expect:
          reconverge_s_max: 5.0     # measured 0, 2.44, 1.61, 0, 4.24 (5 s left: before the end)
          delivery_ratio_tol: 0.011 # measured worst 0.007
          final_err_p_max: 0.23     # measured worst 0.182
  - name: loss-30
    faults: [{kind: loss, p: 0.3, from: 8, until: 11}]
    expect:
      reconverge_s_max: 0.5     # measured 0 on every seed (paper)
      delivery_ratio_tol: 0.021 # measured worst 0.0138
      final_err_p_max: 0.24     # measured worst 0.187
    per_scenario:
      ring10-bpe:
        # Re-converged on seeds 1 and 3 only (4.24 s, 2.73 s): the error is bounded instead.
        expect:
          delivery_ratio_tol: 0.02  # measured worst 0.0133
          final_err_p_max: 0.35     # measured worst 0.276
          peak_err_p_max: 0.49      # measured worst 0.391
  - name: loss-50
    faults: [{kind: loss, p: 0.5, from: 8, until: 11}]
    expect:
      reconverge_s_max: 0.5     # measured 0 on every seed (paper)
      delivery_ratio_tol: 0.012 # measured worst 0.0079
      final_err_p_max: 0.24     # measured worst 0.187
    per_scenario:
      ring10-bpe:
        # Re-converged on seed 1 only (4.94 s): the error is bounded instead.
        expect:
          delivery_ratio_tol: 0.016 # measured worst 0.0105
          final_err_p_max: 0.89     # measured worst 0.71
          peak_err_p_max: 1.2       # measured worst 0.885
  - name: loss-90
    faults: [{kind: loss, p: 0.9, from: 8, until: 11}]
    expect:
      reconverge_s_max: 0.5     # measured 0 on every seed (paper)
      delivery_ratio_tol: 0.01  # measured worst 0.0058
      final_err_p_max: 0.23     # measured worst 0.176
    per_scenario:
      ring10-bpe:
        # The ring diverges: err_p 25 at the end (worst seed), never re-converges.
        expect_fail: true
        expect:
          reconverge_s_max: 5.0     # measured: never, every seed
          final_err_p_max: 0.24     # the baseline's bound; measured worst 25.4

  # ---- Gilbert-Elliott bursts, 8-11 s: 20% of the time bad (every sample lost) --------------
  - name: burst-5
    description: bursts of 5 samples on average (p_leave 0.2)
    faults: [{kind: burst_loss, p_enter: 0.05, p_leave: 0.2, p_bad: 1, from: 8, until: 11}]
    expect:
      reconverge_s_max: 0.5     # measured 0 on every seed (paper)
      final_err_p_max: 0.23     # measured worst 0.183
    per_scenario:
      ring10-bpe:
        # Never re-converges on any seed; err_p 1.9 median, 2.5 worst at the end.
        expect_fail: true
        expect: {reconverge_s_max: 5.0}   # measured: never, every seed
  - name: burst-20
    description: bursts of 20 samples on average (p_leave 0.05)
    faults: [{kind: burst_loss, p_enter: 0.0125, p_leave: 0.05, p_bad: 1, from: 8, until: 11}]
    expect:
      reconverge_s_max: 0.5     # measured 0 on every seed (paper)
      final_err_p_max: 0.23     # measured worst 0.183
    per_scenario:
      ring10-bpe:
        # Diverges: err_p 14 median, 46 worst at the end.
        expect_fail: true
        expect: {reconverge_s_max: 5.0}   # measured: never, every seed

  # ---- latency on every neighbour link for the whole run; jitter and reordering 8-11 s -------
  - name: latency-20ms
    set: {network.neighbor.latency: 0.02}
    expect:
      final_err_p_max: 0.24     # measured worst 0.186 (paper), 0.142 (ring)
      rms_err_p_max: 0.25       # measured worst 0.132 (paper), 0.197 (ring)
  - name: latency-100ms
    set: {network.neighbor.latency: 0.1}
    expect:
      final_err_p_max: 0.22     # measured worst 0.174
      rms_err_p_max: 0.15       # measured worst 0.118
    per_scenario:
      ring10-bpe:
        # 2x the baseline with replay (the default; 9x with delay_compensation: predict, see
        # the latency sweeps below).
        expect:
          final_err_p_max: 0.37     # measured worst 0.29
          rms_err_p_max: 0.41       # measured worst 0.321
  - name: jitter-reorder
    description: 10 ms + U[0, 50 ms] more latency, and 20% of the samples held back 50 ms, 8-11 s
    faults:
      - {kind: delay, latency: 0.01, jitter: 0.05, from: 8, until: 11}
      - {kind: reorder, p: 0.2, extra: 0.05, from: 8, until: 11}
    expect:
      reconverge_s_max: 0.5     # measured 0 on every seed (paper)
      final_err_p_max: 0.24     # measured worst 0.186
    per_scenario:
      ring10-bpe:
        # Never re-converges: err_p 1.6 worst at the end.
        expect_fail: true
        expect: {reconverge_s_max: 5.0}   # measured: never, every seed

  # ---- duplication, 8-11 s -------------------------------------------------------------------
  - name: duplicate
    faults: [{kind: duplicate, p: 0.3, from: 8, until: 11}]
    expect:
      reconverge_s_max: 0.5     # measured 0 on every seed, both formations
      final_err_p_max: 0.24     # measured worst 0.187 (paper), 0.185 (ring)

  # ---- partitions ----------------------------------------------------------------------------
  - name: partition-2s
    description: agents 1..n/2 (with the leader) cut from the others, 8-10 s
    faults: [{kind: partition, from: 8, until: 10, groups: halves}]
    expect:
      reconverge_s_max: 6.0     # measured 5.61, 0.81, 0.27, 0.39, 1.32 (6 s left: before the end)
      final_err_p_max: 0.24     # measured worst 0.184
    per_scenario:
      ring10-bpe:
        # The half without the leader diverges: err_p 239 at the end.
        expect_fail: true
        expect:
          reconverge_s_max: 6.0     # measured: never, every seed
          final_err_p_max: 0.24     # the baseline's bound; measured worst 239
  - name: partition-leader-5s
    description: the leader alone, 8-13 s
    faults: [{kind: partition, from: 8, until: 13, groups: leader_alone}]
    # Both formations diverge (err_p 1e+104 paper, 1e+96 ring at the end).
    expect_fail: true
    expect:
      reconverge_s_max: 3.0     # measured: never, every seed, both formations
      final_err_p_max: 0.24     # the baseline's bound

  # ---- process faults (the last vehicle) -----------------------------------------------------
  - name: crash-restart
    description: the last vehicle's process dies at 8 s and starts again at 10 s (real time only)
    modes: [realtime]
    faults: [{kind: crash, agent: last, at: 8, restart: 10}]
    # Measured with --mode realtime on a loaded machine (load average about 6 on the 2 cores).
    # The monitor declared the process lost in 1 run of 10 (ring seed 3, after 0.46 s): no
    # detect_s_max until it does; the paper's formation re-converged on 2 seeds of 5 (1.25 s,
    # 5.6 s).
    expect:
      final_err_p_max: 0.27     # measured worst 0.216 (paper)
    per_scenario:
      ring10-bpe:
        # Diverges: err_p 323-329 at the end on every seed.
        expect_fail: true
        expect: {final_err_p_max: 0.27}   # measured worst 329
  - name: crash
    description: the last vehicle dies at 12 s for good (its vehicle holds its last command)
    faults: [{kind: crash, agent: last, at: 12}]
    expect:
      detect_s_max: 0.24        # measured 0.19 on every seed, both formations
      final_err_p_max: 1.5      # measured worst 1.16: mostly the dead vehicle's stale estimate
    per_scenario:
      ring10-bpe:
        # The survivors diverge: err_p 6.8e+29 at 16 s (crashed at 8 s, the run overflows and the
        # simulator aborts before 16 s: hence 12 s).
        expect_fail: true
        expect: {final_err_p_max: 1.5}   # measured worst 6.8e+29
  - name: pause-1s
    faults: [{kind: pause, agent: last, from: 8, until: 9}]
    expect:
      reconverge_s_max: 0.5     # measured 0 on every seed (paper)
      detect_s_max: 0.24        # measured 0.19 on every seed
      final_err_p_max: 0.24     # measured worst 0.188
    per_scenario:
      ring10-bpe:
        # Diverges after the pause: err_p 58 median, 60 worst at the end (detected after 0.19 s).
        expect_fail: true
        expect: {reconverge_s_max: 5.0}   # measured: never, every seed
  - name: clock
    description: the last vehicle's clock 10 ms ahead and drifting 100 ppm (real time only)
    modes: [realtime]
    faults: [{kind: clock, agent: last, offset: 0.01, drift_ppm: 100}]
    # Measured with --mode realtime on a loaded machine (load average about 6): the seeds scatter
    # (paper final err_p 0.066-0.35 and 1.4 on seed 3; it has no window end to re-converge from).
    expect:
      final_err_p_max: 1.8      # measured worst 1.4 (paper, seed 3; the others <= 0.351)
    per_scenario:
      ring10-bpe:
        expect:
          final_err_p_max: 0.75     # measured worst 0.593

  # ---- the leader's fix, bandwidth -----------------------------------------------------------
  - name: fix-outage-3s
    faults: [{kind: fix_outage, from: 8, until: 11}]
    expect:
      reconverge_s_max: 1.6     # measured 0.33, 0.18, 0.48, 0.28, 1.21 (paper)
      final_err_p_max: 0.24     # measured worst 0.192
    per_scenario:
      ring10-bpe:
        expect:
          reconverge_s_max: 3.8     # measured 2.25, 1.26, 1.88, 0, 2.97
          final_err_p_max: 0.28     # measured worst 0.218
  - name: bandwidth-20
    description: at most 20 samples/s per link (a fifth of the 100 Hz), 8-11 s
    faults: [{kind: bandwidth, rate: 20, from: 8, until: 11}]
    expect:
      reconverge_s_max: 0.5     # measured 0 on every seed (paper)
      final_err_p_max: 0.24     # measured worst 0.187
    per_scenario:
      ring10-bpe:
        # Never re-converges: err_p 0.89 median, 0.96 worst at the end.
        expect_fail: true
        expect: {reconverge_s_max: 5.0}   # measured: never, every seed

  # ---- everything at once --------------------------------------------------------------------
  - name: combined
    description: 20% loss and 20 ms more latency 8-11 s, and agent 2 paused 9-9.5 s
    faults:
      - {kind: loss, p: 0.2, from: 8, until: 11}
      - {kind: delay, latency: 0.02, from: 8, until: 11}
      - {kind: pause, agent: 2, from: 9, until: 9.5}
    expect:
      reconverge_s_max: 0.5     # measured 0 on every seed, every window (paper)
      detect_s_max: 0.24        # measured 0.19
      final_err_p_max: 0.24     # measured worst 0.187
    per_scenario:
      ring10-bpe:
        # Never re-converges: err_p 1.4 median, 1.5 worst at the end.
        expect_fail: true
        expect: {reconverge_s_max: 5.0}   # measured: never, every seed, every window

  # ---- loss on every neighbour link for the whole run, swept ---------------------------------
  # ---- late neighbour data: the three observer.delay_compensation modes (docs/math.md) -----
  # Neighbour latency on every link for the whole run, swept; the plot of each case is err_p
  # against the latency (docs/robustness.md, "Late neighbour data").
  - name: latency-sweep-replay
    description: neighbour latency 0-100 ms, late estimates replayed at their tick (the default)
    set: {observer.delay_compensation: replay}
    sweep: {key: network.neighbor.latency, values: [0, 0.05, 0.1]}
    expect:
      final_err_p_max: 0.24     # measured worst 0.189
    per_scenario:
      ring10-bpe:
        expect:
          final_err_p_max: 0.37     # measured worst 0.29 (at 0.1; median 0.113 / 0.121 / 0.218)
  - name: latency-sweep-predict
    description: neighbour latency 0-100 ms, the newest estimate predicted to now
    set: {observer.delay_compensation: predict}
    sweep: {key: network.neighbor.latency, values: [0, 0.05, 0.1]}
    expect:
      final_err_p_max: 0.24     # measured worst 0.187
    per_scenario:
      ring10-bpe:
        expect:
          final_err_p_max: 1.4      # measured worst 1.12 (at 0.1; median 0.113 / 0.419 / 1.06)
  - name: latency-sweep-none
    description: neighbour latency 0-100 ms, the newest estimate used as it is
    set: {observer.delay_compensation: none}
    sweep: {key: network.neighbor.latency, values: [0, 0.05, 0.1]}
    expect:
      final_err_p_max: 0.47     # measured worst 0.369 (at 0.1; median 0.117 / 0.111 / 0.27)
    per_scenario:
      ring10-bpe:
        expect:
          final_err_p_max: 1.9      # measured worst 1.47 (at 0.1; median 0.172 / 0.58 / 1.39)

  - name: loss-sweep
    sweep: {key: network.neighbor.loss, values: [0, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9]}
    expect:
      delivery_ratio_tol: 0.018 # measured worst 0.0119 (at 0.7)
      final_err_p_max: 0.24     # measured worst 0.191 (at 0.9)
    per_scenario:
      ring10-bpe:
        # err_p grows with the loss (0.19 at 0 to 86 at 0.9, worst seeds): the curve is the
        # result; what holds at every value is the delivery.
        expect:
          delivery_ratio_tol: 0.01  # measured worst 0.0066 (at 0.7)
