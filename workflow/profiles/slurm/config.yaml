# Example Snakemake profile for a Slurm cluster (Snakemake 7's own --cluster
# support; docs/workflow.md "On a cluster"). Use it from the repository on the
# cluster's login node, after building the apps there (scripts/build.sh):
#
#   snakemake -s workflow/Snakefile --profile workflow/profiles/slurm
#
# Every job (one simulation, or one estimator run + scoring) becomes one
# sbatch job; the report steps run on the login node (localrules). Adapt
# the partition/account to your site; resources per rule can be set with
# --set-resources (e.g. run:mem_mb=8000 for the batch smoother on a long route).
# Each job asks for as many CPUs as its rule's threads (a run: its
# estimator's smoother.threads, rules/runs.smk). Job states come from the
# controller through status.py (scontrol/squeue; sacct only if the cluster
# keeps accounting), so a job Slurm kills (time limit, memory, node failure)
# is a failed job, not one Snakemake waits for forever. Tested against a real
# one-node Slurm (scripts/slurm_local.sh, tests/workflow/test_workflow_slurm.py).
cluster: >-
  mkdir -p slurm-logs &&
  sbatch --parsable
  --job-name=wheelins-{rule}
  --cpus-per-task={threads}
  --mem={resources.mem_mb}
  --time={resources.runtime}
  --output=slurm-logs/{rule}-%j.out
cluster-cancel: scancel
cluster-status: status.py   # next to this file (Snakemake looks in the profile)
default-resources:
  - mem_mb=4000
  - runtime=60          # minutes
jobs: 100               # at most this many jobs queued at once
keep-going: true        # a failed job does not stop the others
rerun-incomplete: true
latency-wait: 60        # shared file systems show outputs late
printshellcmds: false
