"""Schema of results.csv / results.json / results.md (workflow/scripts/collect.py),
from hand-built job folders (status.json as run_job.py writes them)."""
import csv
import json
import math
import os
import tempfile
import unittest

from workflow_test_support import ROOT
import collect
import manifest

REQUIRED = ["dataset", "estimator", "variant", "seed", "drift_mean_pct", "drift_std_pct", "heading_rms_deg",
            "final_pct", "horizontal_rms_m", "wall_s", "samples_per_s"]
NUMERIC = [c for c in manifest.METRIC_COLUMNS]

MANIFEST = """
datasets:
  smoke: {bundled: smoke, seeds: [1, 2]}
  robot-track1: {bundled: robot-track1, seeds: [3]}
estimators:
  ekf: {}
  smoother: {}
"""


def status(job, ok, k):
    s = {"job": job, "status": "ok" if ok else "failed", "log": "/logs/%s/run.log" % job,
         "returncode": 0 if ok else 1, "message": "" if ok else "wheelins_run exited with 1:\nboom"}
    for i, c in enumerate(NUMERIC):
        s[c] = (0.1 * (i + 1) + k) if ok else None
    s["drift_mean_pct"] = None if ok and k == 0 else s["drift_mean_pct"]  # n/a on a short route
    return s


class ResultsSchema(unittest.TestCase):
    def test_columns_rows_and_failures(self):
        with tempfile.TemporaryDirectory(prefix="wheelins_schema_") as out:
            mpath = os.path.join(out, "m.yaml")
            with open(mpath, "w") as f:
                f.write(MANIFEST)
            m = manifest.load(mpath, ROOT)
            jobs = manifest.jobs(m)
            self.assertEqual(len(jobs), 6)
            failed_job = {"dataset": "robot-track1", "estimator": "smoother", "variant": "default", "seed": "3"}
            for k, job in enumerate(jobs):
                d = manifest.job_dir(out, job)
                os.makedirs(d)
                with open(os.path.join(d, "status.json"), "w") as f:
                    json.dump(status(collect.job_name(job), job != failed_job, k), f)
            collect.collect(m, out)

            with open(os.path.join(out, "results.csv")) as f:
                reader = csv.DictReader(f)
                header = reader.fieldnames
                rows = list(reader)
            self.assertEqual(header, manifest.RESULT_COLUMNS)
            for c in REQUIRED:
                self.assertIn(c, header)
            self.assertEqual(len(rows), len(jobs))
            self.assertEqual([(r["dataset"], r["estimator"], r["variant"], r["seed"]) for r in rows],
                             [(j["dataset"], j["estimator"], j["variant"], j["seed"]) for j in jobs])
            for r in rows:
                for c in NUMERIC:
                    if r[c] != "":
                        self.assertTrue(math.isfinite(float(r[c])), (c, r[c]))
                self.assertIn(r["status"], ("ok", "failed"))
            first = rows[0]
            self.assertEqual(first["drift_mean_pct"], "")       # n/a is an empty cell
            self.assertAlmostEqual(float(first["wall_s"]), 0.1 * (NUMERIC.index("wall_s") + 1))
            bad = [r for r in rows if r["status"] == "failed"]
            self.assertEqual(len(bad), 1)
            self.assertEqual((bad[0]["dataset"], bad[0]["estimator"]), ("robot-track1", "smoother"))
            self.assertTrue(all(bad[0][c] == "" for c in NUMERIC))
            self.assertEqual(bad[0]["log"], "/logs/robot-track1/smoother/default/seed_3/run.log")

            with open(os.path.join(out, "results.json")) as f:
                js = json.load(f)
            self.assertEqual(len(js), len(jobs))
            self.assertTrue(all(set(manifest.RESULT_COLUMNS) <= set(r) for r in js))
            self.assertIsNone(js[0]["drift_mean_pct"])

            with open(os.path.join(out, "results.md")) as f:
                md = f.read()
            table = [l for l in md.splitlines() if l.startswith("| smoke") or l.startswith("| robot-track1")]
            self.assertGreaterEqual(len(table), len(jobs))
            self.assertIn("robot-track1/smoother/default/seed_3", md)
            self.assertIn("/logs/robot-track1/smoother/default/seed_3/run.log", md)
            with open(os.path.join(out, "failed.json")) as f:
                self.assertEqual([x["job"] for x in json.load(f)], ["robot-track1/smoother/default/seed_3"])
            with open(os.path.join(out, "comparison.csv")) as f:
                comp = list(csv.DictReader(f))
            self.assertEqual({(c["dataset"], c["estimator"]) for c in comp},
                             {("smoke", "smoother"), ("robot-track1", "smoother")})


if __name__ == "__main__":
    unittest.main()
