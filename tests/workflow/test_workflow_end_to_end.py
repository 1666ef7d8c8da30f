"""The workflow end to end on the smoke dataset (one seed): the Wheel-INS EKF,
the ODO/INS baseline, a variant that fails (an invalid ekf.state_dim) and one
whose divergence monitor fires (ekf.divergence.speed_error 0.05 m/s: the
EKF diverges and recovers, wheelins_run exits 3).

Checks: the report is complete (tables, every <img> of index.html a PNG that
exists); the failing job is reported by name with its log while the others
finish; the rows agree with the runs' own scores; the diverged run is
scored, its events counted by kind in results.csv and marked in results.md
and index.html with their times; every row carries its provenance (the
commit, the derived config's SHA-256, the core count); re-running plans nothing, and a changed
override redoes only its job."""
import csv
import hashlib
import json
import os
import re
import shutil
import subprocess
import tempfile
import unittest

from workflow_test_support import ROOT, job_counts, snakemake
import manifest

MANIFEST = """
datasets:
  smoke: {bundled: smoke, seeds: [7]}
estimators:
  ekf:
    variants:
      default: {}
      broken: {ekf: {state_dim: 7}}
      touchy: {ekf: {divergence: {speed_error: 0.05}}}
  odo_ins: {run: ekf, input: body, overrides: {ekf: {mode: odo_ins}}}
metrics: [drift_mean_pct, heading_rms_deg, final_pct, horizontal_rms_m, wall_s, samples_per_s]
"""
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
BROKEN = "smoke/ekf/broken/seed_7"
TOUCHY = "smoke/ekf/touchy/seed_7"


class EndToEnd(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="wheelins_workflow_")
        cls.manifest = os.path.join(cls.dir, "m.yaml")
        with open(cls.manifest, "w") as f:
            f.write(MANIFEST)
        cls.out = os.path.join(cls.dir, "out")
        cls.result = snakemake(cls.dir, cls.manifest, cls.out, "--keep-going")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def rows(self):
        with open(os.path.join(self.out, "results.csv")) as f:
            return list(csv.DictReader(f))

    def test_failed_job_is_named_with_its_log_and_the_others_finish(self):
        self.assertNotEqual(self.result.returncode, 0, "a failed job must fail the workflow")
        text = self.result.stdout
        m = re.search(r"FAILED job (\S+): log (\S+)", text)
        self.assertIsNotNone(m, text[-3000:])
        self.assertEqual(m.group(1), BROKEN)
        with open(m.group(2)) as f:
            log = f.read()
        self.assertIn("state_dim", log)
        self.assertIn("1 of 4 jobs failed", text)
        status = {(r["estimator"], r["variant"]): r["status"] for r in self.rows()}
        self.assertEqual(status, {("ekf", "default"): "ok", ("ekf", "broken"): "failed",
                                  ("ekf", "touchy"): "ok", ("odo_ins", "default"): "ok"})
        with open(os.path.join(self.out, "results.md")) as f:
            md = f.read()
        self.assertIn(BROKEN, md)
        self.assertIn(m.group(2), md)

    def test_rows_are_the_runs_scores(self):
        for r in self.rows():
            if r["status"] != "ok":
                continue
            job = {k: r[k] for k in ("dataset", "estimator", "variant", "seed")}
            with open(os.path.join(manifest.job_dir(self.out, job), "out", "scores.json")) as f:
                scores = json.load(f)
            self.assertAlmostEqual(float(r["final_pct"]), scores["horizontal_final_pct"], places=9)
            self.assertAlmostEqual(float(r["heading_rms_deg"]), scores["heading_rms_deg"], places=9)
            self.assertAlmostEqual(float(r["horizontal_rms_m"]), scores["horizontal_rms_m"], places=9)
            self.assertGreater(float(r["wall_s"]), 0.0)
            self.assertGreater(float(r["samples_per_s"]), 0.0)
            self.assertEqual(r["drift_mean_pct"] == "", scores["drift_mean_pct"] is None)

    def test_every_row_carries_the_commit_the_configs_hash_and_the_core_count(self):
        head = subprocess.run(["git", "-C", ROOT, "rev-parse", "HEAD"], stdout=subprocess.PIPE, text=True)
        for r in self.rows():
            job = {k: r[k] for k in ("dataset", "estimator", "variant", "seed")}
            with open(os.path.join(manifest.job_dir(self.out, job), "config.yaml"), "rb") as f:
                self.assertEqual(r["config_sha256"], hashlib.sha256(f.read()).hexdigest(), job)
            self.assertEqual(r["cores"], str(os.cpu_count()))
            self.assertEqual(r["threads"], "1")
            if head.returncode == 0:  # a git checkout (else "unknown")
                self.assertRegex(r["commit"], "^%s(-dirty)?$" % head.stdout.strip())
        self.assertEqual(len({r["config_sha256"] for r in self.rows()}), len(self.rows()))  # four configs

    def test_diverged_run_is_scored_and_marked_with_its_events(self):
        rows = {(r["estimator"], r["variant"]): r for r in self.rows()}
        touchy = rows[("ekf", "touchy")]
        job = {k: touchy[k] for k in ("dataset", "estimator", "variant", "seed")}
        out = os.path.join(manifest.job_dir(self.out, job), "out")
        with open(os.path.join(out, "events.csv")) as f:
            events = [l.split(",", 2) for l in f.read().splitlines()[1:]]
        divergences = [e for e in events if e[1] == "divergence"]
        self.assertGreater(len(divergences), 0)
        self.assertEqual(int(touchy["events_total"]), len(events))
        self.assertIn("%d divergence" % len(divergences), touchy["events"])
        self.assertNotEqual(touchy["final_pct"], "")  # scored
        with open(os.path.join(out, "scores.json")) as f:
            scores = json.load(f)
        self.assertEqual(scores["events"]["counts"]["divergence"], len(divergences))
        self.assertEqual(rows[("ekf", "default")]["events"], "none")
        self.assertEqual(rows[("ekf", "default")]["events_total"], "0")
        with open(os.path.join(self.out, "results.md")) as f:
            md = f.read()
        line = [l for l in md.splitlines() if l.startswith("| smoke | ekf | touchy")]
        self.assertEqual(len(line), 1, md)
        self.assertIn("| ok * |", line[0])
        default = [l for l in md.splitlines() if l.startswith("| smoke | ekf | default")][0]
        self.assertIn("| ok |", default)
        self.assertIn("## Runs with events", md)
        self.assertIn("`%s`" % TOUCHY, md)
        first = "t = %.3f s divergence" % float(divergences[0][0])
        self.assertIn(first, md)
        with open(os.path.join(self.out, "index.html")) as f:
            page = f.read()
        self.assertIn('<tr class="events">', page)
        self.assertIn(first, page)
        self.assertNotIn(TOUCHY, [f["job"] for f in json.load(open(os.path.join(self.out, "failed.json")))])

    def test_report_images_exist_and_are_png(self):
        with open(os.path.join(self.out, "index.html")) as f:
            page = f.read()
        images = re.findall(r'<img src="([^"]+)"', page)
        self.assertGreaterEqual(len(images), 6)
        for src in images:
            path = os.path.join(self.out, src)
            self.assertTrue(os.path.isfile(path), src)
            with open(path, "rb") as f:
                self.assertEqual(f.read(8), PNG_MAGIC, src)
        self.assertIn(BROKEN, page)

    def test_rerun_redoes_only_what_changed(self):
        r = snakemake(self.dir, self.manifest, self.out, "-n")
        self.assertEqual(r.returncode, 0, r.stdout[-2000:])
        self.assertNotIn("run", job_counts(r.stdout), r.stdout[-2000:])
        changed = MANIFEST.replace("{ekf: {mode: odo_ins}}", "{ekf: {mode: odo_ins, gating: false}}")
        other = os.path.join(self.dir, "m2.yaml")
        with open(other, "w") as f:
            f.write(changed)
        r = snakemake(self.dir, other, self.out, "-n")
        self.assertEqual(r.returncode, 0, r.stdout[-2000:])
        self.assertEqual(job_counts(r.stdout).get("run"), 1, r.stdout[-2000:])
        self.assertIn("odo_ins", r.stdout.split("rule run:", 1)[1].split("\n\n", 1)[0])


if __name__ == "__main__":
    unittest.main()
