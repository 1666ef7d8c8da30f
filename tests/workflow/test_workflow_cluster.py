"""The example Slurm profile (workflow/profiles/slurm) drives the unchanged
workflow through Snakemake's --cluster support: here with a stand-in sbatch
(tests/workflow/fake_sbatch) that runs each submitted job script locally.
Label `long` (Snakemake polls the cluster jobs: about a minute)."""
import os
import shutil
import subprocess
import tempfile
import unittest

from workflow_test_support import BUILD, ROOT, SNAKEFILE, SNAKEMAKE, job_counts


class SlurmProfile(unittest.TestCase):
    def test_jobs_are_submitted_with_sbatch_and_the_report_is_written(self):
        with tempfile.TemporaryDirectory(prefix="wheelins_cluster_") as d:
            bin_dir = os.path.join(d, "bin")
            os.makedirs(bin_dir)
            shutil.copy(os.path.join(os.path.dirname(os.path.abspath(__file__)), "fake_sbatch"),
                        os.path.join(bin_dir, "sbatch"))
            with open(os.path.join(d, "m.yaml"), "w") as f:
                f.write("datasets: {smoke: {bundled: smoke, seeds: [7]}}\nestimators: {ekf: {}}\n")
            env = dict(os.environ, PATH=bin_dir + os.pathsep + os.environ.get("PATH", ""))
            r = subprocess.run([SNAKEMAKE, "-s", SNAKEFILE, "--profile",
                                os.path.join(ROOT, "workflow", "profiles", "slurm"),
                                "--config", "manifest=" + os.path.join(d, "m.yaml"),
                                "out=" + os.path.join(d, "out"), "build=" + BUILD],
                               cwd=d, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            self.assertEqual(r.returncode, 0, r.stdout[-3000:])
            with open(os.path.join(bin_dir, "sbatch.calls")) as f:
                calls = f.read().splitlines()
            self.assertEqual(sorted(c.split("--job-name=")[1].split()[0] for c in calls),
                             ["wheelins-run", "wheelins-simulate"])
            self.assertTrue(all("--mem=" in c and "--cpus-per-task=1" in c for c in calls), calls)
            self.assertTrue(os.path.isfile(os.path.join(d, "out", "index.html")))
            counts = job_counts(r.stdout)
            self.assertEqual((counts.get("simulate"), counts.get("run")), (1, 1), r.stdout[-2000:])
            self.assertTrue(any(n.startswith("run-") for n in os.listdir(os.path.join(d, "slurm-logs"))))


if __name__ == "__main__":
    unittest.main()
