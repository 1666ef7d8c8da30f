# The default comparison: the README's main job (scripts/run_main.sh).
# Manifest keys: docs/workflow.md. Run it with
#   snakemake -s workflow/Snakefile --cores 2 --keep-going
output: out/compare

datasets:
  smoke:                       # 65 s procedural figure-eight (docs/datasets.md)
    bundled: smoke
    seeds: [7, 8, 9]
  robot-track1:                # the paper's robot route, 1.29 km
    bundled: robot-track1
    seeds: [20201, 20202]

estimators:
  ekf:                         # the Wheel-INS EKF (docs/ekf.md), 21 states
    run: ekf
    input: wheel
  odo_ins:                     # the ODO/INS baseline: body IMU + odometer, same EKF
    run: ekf
    input: body
    overrides: {ekf: {mode: odo_ins}}
  smoother:                    # sliding-window Ceres smoother
    run: smoother
    input: wheel
    variants:                  # whose decisions (docs/smoother.md "Decisions")
      shared: {}               # the EKF's (the default)
      own: {smoother: {decisions: own}}
  batch:                       # full-batch Ceres smoother
    run: batch
    input: wheel
    variants:
      shared: {}
      own: {smoother: {decisions: own}}
  ekf_gnss:                    # the EKF with the simulated RTK receiver (docs/gnss.md)
    run: ekf
    input: wheel
    gnss: true                 # wheel_imu_gnss.yaml
    variants: &outage          # one 30 s GNSS outage every 180 s from 25 s (smoke: one)
      outages: {gnss: {outages: {length: 30, period: 180, first: 25}},
                updates: {wheel_speed_in_wheel_plane: true}}
  batch_gnss:                  # the batch, same fixes and outages: it bridges them
    run: batch
    input: wheel
    gnss: true
    variants: *outage

metrics: [drift_mean_pct, drift_std_pct, heading_rms_deg, final_pct, horizontal_rms_m, wall_s, samples_per_s]

compare:
  reference: ekf/default
  metrics: [drift_mean_pct, final_pct, heading_rms_deg, horizontal_rms_m]
  bootstrap: {resamples: 2000, seed: 20240101}
