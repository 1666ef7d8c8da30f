"""`snakemake -n` on the default manifest (config/compare.yaml) plans one run per job."""
import os
import tempfile
import unittest

from workflow_test_support import ROOT, job_counts, snakemake
import manifest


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


if __name__ == "__main__":
    unittest.main()
