# Example manifest with named variants (config overrides, docs/workflow.md):
# the EKF with 21, 15 and 9 error states (paper Section IV-B), the ODO/INS
# baseline, and the sliding-window smoother with two window lengths, on the
# robot route over three seeds. Run it with
#   snakemake -s workflow/Snakefile --cores 2 --keep-going \
#       --config manifest=config/variants.yaml
output: out/variants

datasets:
  robot-track1:
    bundled: robot-track1
    seeds: [20201, 20202, 20203]

estimators:
  ekf:
    variants:
      21-state: {}
      15-state: {ekf: {state_dim: 15}}
      9-state: {ekf: {state_dim: 9}}
  odo_ins:
    run: ekf
    input: body
    overrides: {ekf: {mode: odo_ins}}
  smoother:
    variants:
      window-2s: {smoother: {window: 2}}
      window-10s: {smoother: {window: 10}}

compare:
  reference: ekf/21-state
