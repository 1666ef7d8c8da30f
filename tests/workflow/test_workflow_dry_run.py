"""`snakemake -n` on the default manifest (config/compare.yaml) plans one run per job."""
import os
import re
import tempfile
import unittest

from workflow_test_support import ROOT, job_counts, snakemake
import manifest


def block_threads(block):
    """The threads of one job block of Snakemake's plan (printed only when above 1)."""
    m = re.search(r"^\s*threads: (\d+)$", block, re.M)
    return int(m.group(1)) if m else 1


class DryRun(unittest.TestCase):
    def test_default_comparison_plans_every_job(self):
        m = manifest.load(os.path.join(ROOT, "config", "compare.yaml"), ROOT)
        with tempfile.TemporaryDirectory(prefix="wheelins_dryrun_") as d:
            r = snakemake(d, os.path.join(ROOT, "config", "compare.yaml"), os.path.join(d, "out"), "-n")
            self.assertEqual(r.returncode, 0, r.stdout[-3000:])
            counts = job_counts(r.stdout)
            self.assertEqual(counts.get("run"), len(manifest.jobs(m)), r.stdout[-3000:])
            self.assertEqual(counts.get("simulate"), sum(len(ds["seeds"]) for ds in m["datasets"].values()))
            for rule in ("collect", "plots", "report", "check", "all"):
                self.assertEqual(counts.get(rule), 1, rule)

    def test_a_run_is_scheduled_with_its_estimators_threads(self):
        with tempfile.TemporaryDirectory(prefix="wheelins_dryrun_") as d:
            path = os.path.join(d, "m.yaml")
            with open(path, "w") as f:
                f.write("datasets: {smoke: {bundled: smoke, seeds: [7]}}\n"
                        "estimators: {ekf: {}, batch: {variants: {two: {smoother: {threads: 2}}}}}\n")
            r = snakemake(d, path, os.path.join(d, "out"), "-n")
            self.assertEqual(r.returncode, 0, r.stdout[-3000:])
            # Snakemake's plan: one block per job, "threads: N" in the blocks of jobs with N > 1.
            blocks = [b for b in r.stdout.split("\n\n") if re.search(r"^rule run:", b, re.M)]
            self.assertEqual(sorted(block_threads(b) for b in blocks), [1, 2], r.stdout[-3000:])


if __name__ == "__main__":
    unittest.main()
