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
import run_job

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
    # Job 1 had a gap and its re-acquisition (run_job.event_fields of events.csv).
    events = EVENTS if k == 1 else []
    s.update(run_job.event_fields(events if ok else None))
    s["events_file"] = "/runs/%s/out/events.csv" % job
    return s


EVENTS = [{"t_s": 1016.505, "kind": "gap", "detail": "IMU gap of 0.505000 s (1016.000000 .. 1016.505000 s)"},
          {"t_s": 1016.505, "kind": "reacquisition", "detail": "after a gap of 0.505000 s, speed 1.500 m/s"}]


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

            # The run with events: counted by kind, marked, listed with its times.
            self.assertEqual([r["events"] for r in rows],
                             ["none", "1 gap, 1 reacquisition", "none", "none", "none", ""])
            self.assertEqual(rows[1]["events_total"], "2")
            self.assertEqual(bad[0]["events"], "")  # unknown for a failed run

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
            marked = [l for l in table if "| ok * |" in l]
            self.assertEqual(len(marked), 1, md)
            self.assertTrue(marked[0].endswith("| 1 gap, 1 reacquisition |"), marked[0])
            self.assertIn("## Runs with events", md)
            self.assertIn("t = 1016.505 s gap: IMU gap of 0.505000 s", md)
            self.assertIn("/runs/%s/out/events.csv" % collect.job_name(jobs[1]), md)
            with open(os.path.join(out, "failed.json")) as f:
                self.assertEqual([x["job"] for x in json.load(f)], ["robot-track1/smoother/default/seed_3"])
            with open(os.path.join(out, "comparison.csv")) as f:
                comp = list(csv.DictReader(f))
            self.assertEqual({(c["dataset"], c["estimator"]) for c in comp},
                             {("smoke", "smoother"), ("robot-track1", "smoother")})


class RunJobEvents(unittest.TestCase):
    """run_job.read_events: wheelins_run's events.csv (wheelins/core/run_events.h)."""

    def write(self, d, text):
        path = os.path.join(d, "events.csv")
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_reads_counts_and_lists_with_times(self):
        with tempfile.TemporaryDirectory(prefix="wheelins_events_") as d:
            path = self.write(d, "t_s,kind,detail\n1016.505000000,gap,IMU gap of 0.5 s, re-acquired\n"
                                 "1030.000000000,restart,t = 1030 s: the window solve failed\n")
            events = run_job.read_events(path)
            self.assertEqual([(e["t_s"], e["kind"]) for e in events], [(1016.505, "gap"), (1030.0, "restart")])
            self.assertEqual(events[0]["detail"], "IMU gap of 0.5 s, re-acquired")
            f = run_job.event_fields(events)
            self.assertEqual(f["events_total"], 2)
            self.assertEqual(f["event_counts"], {"gap": 1, "divergence": 0, "reacquisition": 0, "restart": 1,
                                                 "split": 0})
            self.assertIsNone(run_job.read_events(os.path.join(d, "none.csv")))
            self.assertIsNone(run_job.event_fields(None)["events_total"])

    def test_bad_file_names_the_file_and_the_line(self):
        with tempfile.TemporaryDirectory(prefix="wheelins_events_") as d:
            for text, where in (("t,kind\n", "line 1"), ("t_s,kind,detail\n1.0,meteor,x\n", "line 2"),
                                ("t_s,kind,detail\n1.0,gap,x\nx,gap,y\n", "line 3")):
                path = self.write(d, text)
                with self.assertRaises(ValueError) as e:
                    run_job.read_events(path)
                self.assertIn(path, str(e.exception))
                self.assertIn(where, str(e.exception))


if __name__ == "__main__":
    unittest.main()
