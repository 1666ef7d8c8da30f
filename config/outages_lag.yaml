# The sliding window's smoothed output with a lag as long as an outage
# (issue 19 item 5, beside config/outages.yaml): the KF-GINS protocol's
# first phase (60 s outages every 180 s, the first 120 s after the run's
# first IMU sample) with a 60 s window (`smoother.window`), its smoothed
# output (scores_smoothed.json / vehicle_smoothed.txt) and its causal one,
# against the EKF, on 3 of the protocol's seeds (a 60 s window is about
# 12 x slower than the 5 s default: docs/gnss.md). 2 datasets x 3
# estimators x 3 seeds = 18 jobs:
#   snakemake -s workflow/Snakefile --cores 2 --keep-going \
#       --config manifest=config/outages_lag.yaml
output: out/outages_lag

datasets:
  car-track3:
    bundled: car-track3
    seeds: [1901, 1902, 1903]
  robot-track1:
    bundled: robot-track1
    seeds: [1901, 1902, 1903]

estimators:
  ekf:
    run: ekf
    input: wheel
    gnss: true
    variants: &phase
      phase-120: {gnss: {outages: {length: 60, period: 180, first: 120}},
                  updates: {wheel_speed_in_wheel_plane: true}}
  smoother:                    # the 60 s window, causal output
    run: smoother
    input: wheel
    gnss: true
    variants: &lag
      phase-120: {gnss: {outages: {length: 60, period: 180, first: 120}},
                  updates: {wheel_speed_in_wheel_plane: true},
                  smoother: {window: 60}}
  smoother_smoothed:           # the same window's smoothed output (a run of its own)
    run: smoother
    input: wheel
    gnss: true
    scores: scores_smoothed.json
    trajectory: vehicle_smoothed.txt
    variants: *lag

metrics: [outage_largest_horizontal_rms_m, outage_largest_horizontal_max_m, outage_end_horizontal_rms_m,
          outage_largest_over_distance_pct, outage_outside_heading_rms_deg, wall_s]

compare:
  reference: ekf/*
  metrics: [outage_largest_horizontal_rms_m, outage_end_horizontal_rms_m]
  bootstrap: {resamples: 2000, seed: 20240101}

pooled:
  reference: ekf
  metrics: [outage_largest_horizontal_rms_m, outage_end_horizontal_rms_m]
