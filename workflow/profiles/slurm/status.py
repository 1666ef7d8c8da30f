#!/usr/bin/python3
"""Snakemake's cluster status command for Slurm, without sacct.

  status.py JOBID      prints one line: running, success or failed

Snakemake (--cluster-status, workflow/profiles/slurm/config.yaml) calls it
with the id `sbatch --parsable` printed (`id` or `id;cluster`) to learn
whether a submitted job finished. The job's state comes from the controller
(`scontrol show job`, which knows a job until MinJobAge after its end,
default 300 s), else from `squeue --states=all`, and only when the cluster
keeps accounting (`scontrol show config`: AccountingStorageType other than
accounting_storage/none) from `sacct`; so it works on a cluster without
accounting, which sacct alone does not. Slurm states map to Snakemake's as
in STATES: COMPLETED is success; a job Slurm ended otherwise (FAILED,
CANCELLED, TIMEOUT, OUT_OF_MEMORY, NODE_FAIL, ...) is failed, which the job
markers of Snakemake's default check would never learn (the job script does
not run to its end), so Snakemake would wait forever; the states of a queued
or running job are running.

A job no source knows (finished longer than MinJobAge ago, e.g. a Snakemake
restarted with --rerun-incomplete much later) is reported failed, with the
reason on stderr: Snakemake then re-runs it, the safe side. A controller that
does not answer (any other error of scontrol) is running for this poll, with
the error on stderr, so a restarting slurmctld does not fail the jobs.
"""
import subprocess
import sys

SUCCESS, FAILED, RUNNING = "success", "failed", "running"
# Slurm job states (squeue(1) "JOB STATE CODES") -> Snakemake's status.
STATES = {
    "COMPLETED": SUCCESS,
    "BOOT_FAIL": FAILED, "CANCELLED": FAILED, "DEADLINE": FAILED, "FAILED": FAILED,
    "NODE_FAIL": FAILED, "OUT_OF_MEMORY": FAILED, "PREEMPTED": FAILED, "REVOKED": FAILED,
    "SPECIAL_EXIT": FAILED, "TIMEOUT": FAILED,
    "COMPLETING": RUNNING, "CONFIGURING": RUNNING, "PENDING": RUNNING, "REQUEUED": RUNNING,
    "REQUEUE_FED": RUNNING, "REQUEUE_HOLD": RUNNING, "RESIZING": RUNNING, "RESV_DEL_HOLD": RUNNING,
    "RUNNING": RUNNING, "SIGNALING": RUNNING, "STAGE_OUT": RUNNING, "STOPPED": RUNNING,
    "SUSPENDED": RUNNING,
}
UNKNOWN_JOB = "Invalid job id specified"  # scontrol's message for a job it does not know
NO_ACCOUNTING = "accounting_storage/none"


def run(cmd):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def field(text, key):
    """The value of KEY=VALUE in scontrol's one-line output, or None."""
    for token in text.split():
        k, sep, v = token.partition("=")
        if sep and k == key:
            return v
    return None


def base_state(state):
    """'CANCELLED by 0' / 'CANCELLED+' -> 'CANCELLED'."""
    return state.split()[0].rstrip("+") if state.strip() else ""


def slurm_state(jobid, run=run):
    """The job's Slurm state, "" when no source knows the job, or None when the
    controller did not answer. `run` runs a command (tests pass a stand-in)."""
    r = run(["scontrol", "show", "job", "--oneliner", jobid])
    if r.returncode == 0:
        return base_state(field(r.stdout, "JobState") or "")
    if UNKNOWN_JOB not in r.stderr:
        print("status.py: scontrol show job %s: %s" % (jobid, r.stderr.strip()), file=sys.stderr)
        return None
    r = run(["squeue", "--noheader", "--states=all", "--jobs=" + jobid, "--format=%T"])
    if r.returncode == 0 and r.stdout.strip():
        return base_state(r.stdout.strip().splitlines()[0])
    cfg = run(["scontrol", "show", "config"])
    if cfg.returncode == 0 and NO_ACCOUNTING not in cfg.stdout:
        r = run(["sacct", "--noheader", "--allocations", "--parsable2", "--format=State", "--jobs=" + jobid])
        if r.returncode == 0 and r.stdout.strip():
            return base_state(r.stdout.strip().splitlines()[0])
    return ""


def status(jobid, run=run):
    """Snakemake's status of a job id as sbatch --parsable printed it."""
    jobid = jobid.split(";")[0].strip()
    state = slurm_state(jobid, run)
    if state is None:
        return RUNNING
    if state == "":
        print("status.py: job %s is unknown to scontrol and squeue (ended longer than MinJobAge ago?) "
              "and there is no accounting: reported failed, Snakemake re-runs it" % jobid, file=sys.stderr)
        return FAILED
    if state not in STATES:
        print("status.py: job %s has the unknown Slurm state %r: reported failed" % (jobid, state),
              file=sys.stderr)
        return FAILED
    return STATES[state]


def main(argv):
    if len(argv) != 2:
        print("usage: status.py JOBID", file=sys.stderr)
        return 2
    print(status(argv[1]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
