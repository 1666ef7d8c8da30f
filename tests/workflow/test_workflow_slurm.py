"""The Slurm profile (workflow/profiles/slurm) against a real one-node Slurm:
scripts/slurm_local.sh starts Debian's munged, slurmctld and slurmd on this
machine (installing them when missing; accounting off) before the tests and
stops them after. A small manifest runs to the end through the profile, each
simulation and run a Slurm job, and the job made to fail is named; the
profile's status command (status.py, no sacct) tells finished, failed and
cancelled Slurm jobs apart. Skipped, with the reason, where the machine
cannot run Slurm (not root, packages not installable: exit 77 of
slurm_local.sh), unless WHEELINS_REQUIRE_SLURM=1 (CI sets it: there it must
run). ctest labels `long;slurm` (docs/workflow.md "On a cluster").
"""
import csv
import importlib.util
import os
import re
import shutil
import subprocess
import tempfile
import time
import unittest

from workflow_test_support import BUILD, ROOT, SNAKEFILE, SNAKEMAKE, job_counts

SLURM_LOCAL = os.path.join(ROOT, "scripts", "slurm_local.sh")
PROFILE = os.path.join(ROOT, "workflow", "profiles", "slurm")
STATUS = os.path.join(PROFILE, "status.py")
CANNOT_RUN = 77  # slurm_local.sh: this machine cannot run Slurm
REQUIRE = "WHEELINS_REQUIRE_SLURM"  # "1" (.ci/run): a machine that cannot run Slurm fails the test
SETTLE_S = 60  # a finished job's state settles within this (the node runs it at once)
BATCH_THREADS = min(2, os.cpu_count())  # the node has os.cpu_count() CPUs

spec = importlib.util.spec_from_file_location("slurm_status", STATUS)
slurm_status = importlib.util.module_from_spec(spec)
spec.loader.exec_module(slurm_status)

MANIFEST = """
datasets: {smoke: {bundled: smoke, seeds: [7]}}
estimators:
  ekf:
    variants:
      default: {}
      bad-state: {ekf: {state_dim: 7}}   # wheelins_run rejects it: the failed job
  batch:
    variants: {two-threads: {smoother: {threads: %d}}}
""" % BATCH_THREADS


class Done:
    """A finished command as subprocess.run returns it (the stand-in of StatusCommand)."""

    def __init__(self, returncode, stdout="", stderr=""):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


class StatusCommand(unittest.TestCase):
    """status.py's decisions on the answers of stand-in Slurm commands."""

    def answers(self, table):
        """A stand-in of status.run answering by the command's first three words; the calls made."""
        calls = []

        def run(cmd):
            key = " ".join(cmd[:3])
            calls.append(key)
            return table.get(key, Done(1, stderr="not expected"))
        return run, calls

    def test_a_purged_job_without_accounting_is_failed_and_sacct_is_not_asked(self):
        run, calls = self.answers({
            "scontrol show job": Done(1, stderr="slurm_load_jobs error: Invalid job id specified"),
            "squeue --noheader --states=all": Done(0, ""),
            "scontrol show config": Done(0, "AccountingStorageType   = accounting_storage/none"),
        })
        self.assertEqual(slurm_status.status("12;cluster", run), slurm_status.FAILED)
        self.assertEqual(calls, ["scontrol show job", "squeue --noheader --states=all", "scontrol show config"])

    def test_a_purged_job_with_accounting_is_asked_of_sacct(self):
        run, calls = self.answers({
            "scontrol show job": Done(1, stderr="slurm_load_jobs error: Invalid job id specified"),
            "squeue --noheader --states=all": Done(0, ""),
            "scontrol show config": Done(0, "AccountingStorageType   = accounting_storage/slurmdbd"),
            "sacct --noheader --allocations": Done(0, "COMPLETED\n"),
        })
        self.assertEqual(slurm_status.status("12", run), slurm_status.SUCCESS)

    def test_a_controller_that_does_not_answer_is_running(self):
        run, _ = self.answers({"scontrol show job": Done(1, stderr="Unable to contact slurm controller")})
        self.assertEqual(slurm_status.status("12", run), slurm_status.RUNNING)

    def test_states_with_a_reason_map_to_snakemakes(self):
        for state, want in (("CANCELLED by 0", "failed"), ("COMPLETED", "success"), ("PENDING", "running"),
                            ("TIMEOUT", "failed"), ("OUT_OF_MEMORY", "failed"), ("COMPLETING", "running")):
            run, _ = self.answers({"scontrol show job": Done(0, "JobId=12 JobName=x JobState=%s Reason=None" % state)})
            self.assertEqual(slurm_status.status("12", run), want, state)


class RealSlurm(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="wheelins_slurm_")
        cls.cluster = os.path.join(cls.tmp, "cluster")
        r = subprocess.run([SLURM_LOCAL, "start", cls.cluster], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
        if r.returncode != 0:
            subprocess.run([SLURM_LOCAL, "stop", cls.cluster])
            shutil.rmtree(cls.tmp, ignore_errors=True)
            if r.returncode == CANNOT_RUN and os.environ.get(REQUIRE) != "1":
                raise unittest.SkipTest("no local Slurm on this machine: " + r.stdout.strip().splitlines()[-1])
            raise RuntimeError("scripts/slurm_local.sh start failed:\n" + r.stdout[-3000:])
        cls.env = dict(os.environ, SLURM_CONF=os.path.join(cls.cluster, "slurm.conf"))

    @classmethod
    def tearDownClass(cls):
        subprocess.run([SLURM_LOCAL, "stop", cls.cluster])
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def slurm(self, *cmd):
        r = subprocess.run(list(cmd), env=self.env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.assertEqual(r.returncode, 0, "%s: %s" % (" ".join(cmd), r.stderr))
        return r.stdout.strip()

    def settled_status(self, jobid):
        """status.py's answer once it is no longer running."""
        deadline = time.monotonic() + SETTLE_S
        while True:
            s = self.slurm(STATUS, jobid)
            if s != slurm_status.RUNNING or time.monotonic() > deadline:
                return s
            time.sleep(0.5)

    def job_field(self, jobid, key):
        return slurm_status.field(self.slurm("scontrol", "show", "job", "--oneliner", jobid), key)

    def test_status_tells_completed_failed_and_cancelled_jobs_apart(self):
        ok = self.slurm("sbatch", "--parsable", "--output=/dev/null", "--wrap", "true")
        bad = self.slurm("sbatch", "--parsable", "--output=/dev/null", "--wrap", "exit 3")
        long = self.slurm("sbatch", "--parsable", "--output=/dev/null", "--wrap", "sleep 300")
        self.assertEqual(self.settled_status(ok), "success")
        self.assertEqual(self.settled_status(bad), "failed")
        self.assertEqual(self.job_field(bad, "ExitCode"), "3:0")
        self.slurm("scancel", long)
        self.assertEqual(self.settled_status(long), "failed")
        self.assertEqual(self.job_field(long, "JobState"), "CANCELLED")

    def test_a_manifest_runs_to_the_end_through_the_profile_and_the_failed_job_is_named(self):
        d = os.path.join(self.tmp, "work")
        os.makedirs(d)
        with open(os.path.join(d, "m.yaml"), "w") as f:
            f.write(MANIFEST)
        out = os.path.join(d, "out")
        r = subprocess.run([SNAKEMAKE, "-s", SNAKEFILE, "--profile", PROFILE,
                            "--default-resources", "mem_mb=500", "runtime=10",
                            "--config", "manifest=" + os.path.join(d, "m.yaml"), "out=" + out, "build=" + BUILD],
                           cwd=d, env=self.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        # The report is complete; the final check fails naming the failed job and its log.
        self.assertNotEqual(r.returncode, 0, r.stdout[-3000:])
        self.assertRegex(r.stdout, r"FAILED job smoke/ekf/bad-state/seed_7: log \S+/run\.log")
        self.assertTrue(os.path.isfile(os.path.join(out, "index.html")), r.stdout[-3000:])
        with open(os.path.join(out, "results.csv")) as f:
            rows = {(row["estimator"], row["variant"]): row for row in csv.DictReader(f)}
        self.assertEqual({k: v["status"] for k, v in rows.items()},
                         {("ekf", "default"): "ok", ("ekf", "bad-state"): "failed", ("batch", "two-threads"): "ok"})
        self.assertGreater(float(rows[("batch", "two-threads")]["horizontal_rms_m"]), 0)
        self.assertEqual(rows[("batch", "two-threads")]["threads"], str(BATCH_THREADS))
        # Every simulation and run was a Slurm job that the controller saw complete, with the
        # CPUs of its rule's threads; the report steps ran here.
        counts = job_counts(r.stdout)
        self.assertEqual((counts.get("simulate"), counts.get("run")), (1, 3), r.stdout[-2000:])
        ext = re.findall(r"Submitted job \d+ with external jobid '(\d+)'", r.stdout)
        self.assertEqual(len(ext), 4, r.stdout[-3000:])
        cpus = {}
        for jobid in ext:
            self.assertEqual(self.job_field(jobid, "JobState"), "COMPLETED", jobid)
            name = self.job_field(jobid, "JobName")
            cpus.setdefault(name, []).append(int(self.job_field(jobid, "CPUs/Task")))
            self.assertTrue(os.path.isfile(os.path.join(d, "slurm-logs", "%s-%s.out" % (
                name.replace("wheelins-", ""), jobid))), jobid)
        self.assertEqual(sorted(cpus["wheelins-run"]), [1, 1, BATCH_THREADS])
        self.assertEqual(cpus["wheelins-simulate"], [1])


if __name__ == "__main__":
    unittest.main()
