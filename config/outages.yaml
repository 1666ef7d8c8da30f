# The KF-GINS outage protocol (issue 19 items 4, 5 and 9; docs/workflow.md
# "GNSS outages"): GNSS-aided runs with 60 s GNSS outages every 180 s, the
# schedule repeated shifted by 60 s and by 120 s (three phases: the first
# outage 120, 180 or 240 s after the run's first IMU sample; `gnss.outages`,
# wheelins/core/outage_schedule.h), on the bundled car and robot routes with
# MEMS errors over 20 seeds, for the EKF, the batch and the sliding window
# (its causal output; the smoothed output with a lag as long as an outage is
# config/outages_lag.yaml). Each run writes the
# outages it applied to gnss_outages.txt and is scored inside them
# (wheelins_score --outages, unaligned). Its table (pooled.csv, results.md,
# index.html): per estimator the RMS of the per-outage largest horizontal
# error averaged over the phases and seeds, and its ratio to the EKF's.
# The runs start from the datasets' wheel_imu_gnss.yaml (`gnss: true`: the
# RTK-fixed 1 Hz receiver of the simulator, docs/datasets.md); 2 datasets x 3
# estimators x 3 phases x 20 seeds = 360 jobs. Run it with
#   snakemake -s workflow/Snakefile --cores 2 --keep-going \
#       --config manifest=config/outages.yaml
output: out/outages

datasets:
  car-track3:
    bundled: car-track3
    seeds: [1901, 1902, 1903, 1904, 1905, 1906, 1907, 1908, 1909, 1910,
            1911, 1912, 1913, 1914, 1915, 1916, 1917, 1918, 1919, 1920]
  robot-track1:
    bundled: robot-track1
    seeds: [1901, 1902, 1903, 1904, 1905, 1906, 1907, 1908, 1909, 1910,
            1911, 1912, 1913, 1914, 1915, 1916, 1917, 1918, 1919, 1920]

estimators:
  ekf:
    run: ekf
    input: wheel
    gnss: true                 # the datasets' wheel_imu_gnss.yaml (docs/datasets.md)
    # The three phases (a YAML anchor: the same for every estimator; the
    # comparison and the pooled table pair the runs by phase and seed).
    # With GNSS the vertical velocity is observed, so the wheel-speed row
    # compares the wheel speed with the speed in the wheel plane (exact on
    # a slope; the level row, the paper's, is short by V (1 - cos theta) on
    # the car's hills: docs/config.md `updates.wheel_speed_in_wheel_plane`).
    variants: &phases
      phase-120: {gnss: {outages: {length: 60, period: 180, first: 120}},
                  updates: {wheel_speed_in_wheel_plane: true}}
      phase-180: {gnss: {outages: {length: 60, period: 180, first: 180}},
                  updates: {wheel_speed_in_wheel_plane: true}}
      phase-240: {gnss: {outages: {length: 60, period: 180, first: 240}},
                  updates: {wheel_speed_in_wheel_plane: true}}
  batch:
    run: batch
    input: wheel
    gnss: true                 # the datasets' wheel_imu_gnss.yaml (docs/datasets.md)
    variants: *phases
  smoother:                    # the sliding window, causal output
    run: smoother
    input: wheel
    gnss: true                 # the datasets' wheel_imu_gnss.yaml (docs/datasets.md)
    variants: *phases

metrics: [outage_largest_horizontal_rms_m, outage_largest_horizontal_max_m, outage_end_horizontal_rms_m,
          outage_largest_over_distance_pct, outage_outside_horizontal_rms_m, outage_outside_heading_rms_deg,
          wall_s]

compare:
  reference: ekf/*            # each phase against the EKF's run of the same phase
  metrics: [outage_largest_horizontal_rms_m, outage_end_horizontal_rms_m, outage_outside_heading_rms_deg]
  bootstrap: {resamples: 2000, seed: 20240101}

pooled:
  reference: ekf
  metrics: [outage_largest_horizontal_rms_m, outage_end_horizontal_rms_m, outage_largest_over_distance_pct,
            outage_outside_heading_rms_deg]

plots:
  bars: [outage_largest_horizontal_rms_m, outage_end_horizontal_rms_m, outage_outside_heading_rms_deg]
