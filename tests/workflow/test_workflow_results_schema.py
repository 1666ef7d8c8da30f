"""Schema of results.csv / results.json / results.md (workflow/scripts/collect.py),
from hand-built job folders (status.json as run_job.py writes them)."""
import csv
import hashlib
import json
import math
import os
import subprocess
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
    s.update(provenance(k))
    return s


def provenance(k):
    """run_job.py's provenance fields of job k (a failed run has them too)."""
    return {"commit": "%040x" % (k + 1), "config_sha256": "%064x" % (k + 100), "cores": 2 + k, "threads": 1 + k % 2}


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
            # Provenance of every row, the failed one's too.
            self.assertEqual(header[-len(manifest.PROVENANCE_COLUMNS):], manifest.PROVENANCE_COLUMNS)
            self.assertEqual([{c: r[c] for c in manifest.PROVENANCE_COLUMNS} for r in rows],
                             [{c: str(v) for c, v in provenance(k).items()} for k in range(len(jobs))])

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


class RunJobProvenance(unittest.TestCase):
    """run_job.py's provenance: the commit, the config's hash, the granted threads."""

    def git(self, d, *args):
        subprocess.run(["git", "-C", d, "-c", "user.name=t", "-c", "user.email=t@t"] + list(args), check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def test_commit_is_head_and_marked_dirty_with_a_changed_tracked_file(self):
        with tempfile.TemporaryDirectory(prefix="wheelins_commit_") as d:
            self.assertEqual(run_job.project_commit(d), "unknown")  # not a git checkout
            self.git(d, "init", "-q")
            with open(os.path.join(d, "a.txt"), "w") as f:
                f.write("a\n")
            self.git(d, "add", "a.txt")
            self.git(d, "commit", "-q", "-m", "a")
            head = subprocess.run(["git", "-C", d, "rev-parse", "HEAD"], stdout=subprocess.PIPE,
                                  text=True).stdout.strip()
            with open(os.path.join(d, "untracked.txt"), "w") as f:
                f.write("not part of the commit\n")
            self.assertEqual(run_job.project_commit(d), head)
            with open(os.path.join(d, "a.txt"), "w") as f:
                f.write("b\n")
            self.assertEqual(run_job.project_commit(d), head + "-dirty")

    def test_config_hash_and_granted_threads(self):
        with tempfile.TemporaryDirectory(prefix="wheelins_hash_") as d:
            path = os.path.join(d, "config.yaml")
            with open(path, "w") as f:
                f.write("smoother: {threads: 2}\n")
            self.assertEqual(run_job.file_sha256(path), hashlib.sha256(b"smoother: {threads: 2}\n").hexdigest())
        over = {"smoother": {"threads": 4, "window": 5}, "ekf": {"state_dim": 15}}
        self.assertEqual(run_job.capped_threads(over, 2),
                         {"smoother": {"threads": 2, "window": 5}, "ekf": {"state_dim": 15}})
        self.assertEqual(run_job.capped_threads(over, 8), over)
        self.assertEqual(over["smoother"]["threads"], 4)  # not modified in place
        self.assertEqual(run_job.capped_threads({"ekf": {}}, 1), {"ekf": {}})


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
