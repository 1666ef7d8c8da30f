# Shared against own decisions (docs/smoother.md "Decisions"): the batch and
# the sliding window on the EKF's decisions (smoother.decisions: shared, the
# default) and on their own (own: the front end asked about the smoother's
# own estimate, no gate), beside the EKF, on the bundled routes with MEMS
# errors. Manifest keys: docs/workflow.md. Run it with
#   snakemake -s workflow/Snakefile --cores 2 --keep-going \
#       --config manifest=config/decisions.yaml
output: out/decisions

datasets:
  robot-track1: {bundled: robot-track1, seeds: [101, 102, 103, 104, 105]}
  car-track3:   {bundled: car-track3, seeds: [201, 202, 203, 204, 205]}

estimators:
  ekf: {run: ekf, input: wheel}
  batch:
    run: batch
    input: wheel
    variants: {shared: {}, own: {smoother: {decisions: own}}}
  smoother:
    run: smoother
    input: wheel
    variants: {shared: {}, own: {smoother: {decisions: own}}}

metrics: [drift_mean_pct, drift_std_pct, heading_rms_deg, final_pct, horizontal_rms_m, wall_s]

compare:
  reference: batch/shared
  metrics: [drift_mean_pct, final_pct, heading_rms_deg, horizontal_rms_m]
  bootstrap: {resamples: 2000, seed: 20240101}
