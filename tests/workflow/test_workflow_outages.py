"""GNSS outages in the workflow (docs/workflow.md "GNSS outages"), until the GNSS aiding
writes gnss_outages.txt with a stand-in wheelins_run (tests/workflow/fake_gnss_run: the
truth moved across the track by growth * (t - start) inside each outage) and this build's
wheelins_score, through Snakemake on a dataset given by its config and truth:

- variants set a nested mapping (gnss.outages) over the estimator's overrides;
- the run rule finds the run's gnss_outages.txt and scores the outages (wheelins_score
  --outages into outage_scores.json): status.json and results.csv carry the outage_*
  columns, equal to the figures of the construction (computed here, evaluation/outages.h);
- the comparison against "ekf/*" pairs each phase with the EKF's same phase, and the pooled
  table (pooled.csv) averages over phases: ratio = the ratio of the growths;
- index.html shows the outage error plot; a run without gnss_outages.txt has empty
  outage columns.
Also the config/outages.yaml manifest: its shape (datasets, estimators, phases, seeds)."""
import csv
import json
import math
import os
import re
import shutil
import tempfile
import unittest

from workflow_test_support import BUILD, ROOT, snakemake
import manifest

HERE = os.path.dirname(os.path.abspath(__file__))
T0, DURATION, DT = 1000.0, 60.0, 0.1   # truth span [s] and record interval [s]
SPEED, HEADING = 2.0, math.radians(30.0)
GROWTH = {"ekf": 0.2, "batch": 0.05}    # [m/s] error growth in an outage (fake.growth)
PHASES = {"early": [[T0 + 10.0, T0 + 20.0], [T0 + 35.0, T0 + 45.0]],
          "late": [[T0 + 15.05, T0 + 25.05]]}
MANIFEST = """
datasets:
  line: {configs: {wheel: %(base)s}, truth: %(truth)s}
estimators:
  ekf:
    overrides: {fake: {growth: %(g_ekf)r}}
    variants: &phases
      early: {gnss: {outages: %(early)s}}
      late: {gnss: {outages: %(late)s}}
  batch:
    overrides: {fake: {growth: %(g_batch)r}}
    variants: *phases
  plain: {overrides: {gnss: {outages: []}, fake: {growth: 0.0}}}
metrics: [outage_largest_horizontal_rms_m, outage_end_horizontal_rms_m, wall_s]
compare: {reference: "ekf/*", metrics: [outage_largest_horizontal_rms_m]}
pooled: {reference: ekf, metrics: [outage_largest_horizontal_rms_m]}
"""


def truth_times():
    n = int(round(DURATION / DT)) + 1
    return [T0 + i * DT for i in range(n)]


def write_truth(path):
    with open(path, "w") as f:
        f.write("# wheelins-truth v1\n# t p_wheel_n(3) v_wheel_n(3) rpy_vehicle(3) rpy_imu(3) p_imu_n(3) distance\n")
        for t in truth_times():
            d = SPEED * (t - T0)
            n, e = d * math.cos(HEADING), d * math.sin(HEADING)
            vn, ve = SPEED * math.cos(HEADING), SPEED * math.sin(HEADING)
            yaw = math.degrees(HEADING)
            f.write(" ".join("%.9f" % x for x in (t, n, e, 0, vn, ve, 0, 0, 0, yaw, 0, 0, yaw, n, e, 0, d)) + "\n")


def expected_largest_rms(growth, outages):
    """RMS over the outages of growth * (last epoch inside - start) (the error grows)."""
    largest = []
    for s, u in outages:
        last = max(t for t in truth_times() if s <= t < u)
        largest.append(growth * (last - s))
    return math.sqrt(sum(x * x for x in largest) / len(largest))


class OutagesManifest(unittest.TestCase):
    def test_kf_gins_protocol_manifest(self):
        m = manifest.load(os.path.join(ROOT, "config", "outages.yaml"), ROOT)
        self.assertEqual(set(m["datasets"]), {"car-track3", "robot-track1"})
        self.assertEqual(set(m["estimators"]), {"ekf", "batch", "smoother"})
        for est in m["estimators"].values():
            firsts = sorted(v["gnss"]["outages"]["first"] for v in est["variants"].values())
            self.assertEqual(firsts, [120, 180, 240])  # shifted by 60 s and 120 s
            for v in est["variants"].values():
                self.assertEqual((v["gnss"]["outages"]["length"], v["gnss"]["outages"]["period"]), (60, 180))
                self.assertTrue(v["updates"]["wheel_speed_in_wheel_plane"])
        self.assertTrue(all(len(d["seeds"]) == 20 for d in m["datasets"].values()))
        self.assertEqual(m["pooled"]["reference"], "ekf")
        self.assertIn("outage_largest_horizontal_rms_m", m["pooled"]["metrics"])
        self.assertEqual(m["compare"]["reference"], ("ekf", "*"))
        # Every run starts from the dataset's GNSS-aided config.
        for name, est in m["estimators"].items():
            self.assertTrue(est["gnss"], name)
            self.assertTrue(manifest.base_config(m, "out", "car-track3", name, "1901").endswith(
                os.path.join("seed_1901", "wheel_imu_gnss.yaml")))


    def test_lag_manifest_smooths_over_an_outage(self):
        m = manifest.load(os.path.join(ROOT, "config", "outages_lag.yaml"), ROOT)
        self.assertEqual(m["estimators"]["smoother_smoothed"]["scores"], "scores_smoothed.json")
        for name in ("smoother", "smoother_smoothed"):
            for v in m["estimators"][name]["variants"].values():
                self.assertEqual(v["smoother"]["window"], v["gnss"]["outages"]["length"])


class OutagesEndToEnd(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="wheelins_outages_")
        build = os.path.join(cls.dir, "build")
        apps = os.path.join(build, "apps")
        os.makedirs(apps)
        shutil.copy(os.path.join(HERE, "fake_gnss_run"), os.path.join(apps, "wheelins_run"))
        # This build's scorer; no simulation (the dataset is given by its config), so a
        # stand-in wheelins_simulate that fails if called. Every app present: the workflow's
        # build_apps rule has nothing to do.
        score = os.path.join(BUILD, "apps", "wheelins_score")
        if not os.access(score, os.X_OK):
            raise RuntimeError("%s is missing: build the wheelins_score target first" % score)
        os.symlink(score, os.path.join(apps, "wheelins_score"))
        with open(os.path.join(apps, "wheelins_simulate"), "w") as f:
            f.write("#!/bin/sh\necho 'not used by this test' >&2\nexit 1\n")
        os.chmod(os.path.join(apps, "wheelins_simulate"), 0o755)
        truth = os.path.join(cls.dir, "truth.txt")
        write_truth(truth)
        base = os.path.join(cls.dir, "base.yaml")
        with open(base, "w") as f:
            f.write("truth: {path: truth.txt}\ngnss: {outages: []}\nfake: {growth: 0.0}\n")
        cls.manifest = os.path.join(cls.dir, "m.yaml")
        with open(cls.manifest, "w") as f:
            f.write(MANIFEST % {"base": base, "truth": truth, "g_ekf": GROWTH["ekf"], "g_batch": GROWTH["batch"],
                                "early": json.dumps(PHASES["early"]), "late": json.dumps(PHASES["late"])})
        cls.out = os.path.join(cls.dir, "out")
        cls.result = snakemake(cls.dir, cls.manifest, cls.out, "build=" + build)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def rows(self):
        with open(os.path.join(self.out, "results.csv")) as f:
            return {(r["estimator"], r["variant"]): r for r in csv.DictReader(f)}

    def test_outage_columns_are_the_constructed_figures(self):
        self.assertEqual(self.result.returncode, 0, self.result.stdout[-3000:])
        rows = self.rows()
        for est, growth in GROWTH.items():
            for phase, outages in PHASES.items():
                r = rows[(est, phase)]
                self.assertEqual(r["status"], "ok")
                self.assertEqual(int(r["outage_count"]), len(outages))
                self.assertEqual(int(r["outage_skipped"]), 0)
                self.assertAlmostEqual(float(r["outage_largest_horizontal_rms_m"]),
                                       expected_largest_rms(growth, outages), places=5)
                # The error is largest at the end: the end RMS is the same figure.
                self.assertAlmostEqual(float(r["outage_end_horizontal_rms_m"]),
                                       float(r["outage_largest_horizontal_rms_m"]), places=9)
                self.assertAlmostEqual(float(r["outage_outside_horizontal_rms_m"]), 0.0, places=5)
                self.assertAlmostEqual(float(r["outage_distance_m"]),
                                       SPEED * sum(u - s for s, u in outages), places=4)
                job = manifest.job_dir(self.out, {"dataset": "line", "estimator": est, "variant": phase,
                                                  "seed": manifest.NO_SEED})
                with open(os.path.join(job, "status.json")) as f:
                    self.assertEqual(json.load(f)["outages"], outages)
                self.assertTrue(os.path.isfile(os.path.join(job, "outage_scores.json")))
        # A run with an empty outage file scores zero outages: every epoch outside.
        plain = rows[("plain", "default")]
        self.assertEqual(int(plain["outage_count"]), 0)
        self.assertEqual(plain["outage_largest_horizontal_rms_m"], "")

    def test_phases_pair_with_the_same_phase_and_pool(self):
        self.assertEqual(self.result.returncode, 0, self.result.stdout[-3000:])
        ratio = GROWTH["batch"] / GROWTH["ekf"]
        with open(os.path.join(self.out, "comparison.csv")) as f:
            comp = {(c["estimator"], c["variant"]): c for c in csv.DictReader(f)}
        for phase in PHASES:
            self.assertEqual(comp[("batch", phase)]["reference"], "ekf/" + phase)
            self.assertAlmostEqual(float(comp[("batch", phase)]["mean_ratio"]), ratio, places=5)
        with open(os.path.join(self.out, "pooled.csv")) as f:
            pooled = {p["estimator"]: p for p in csv.DictReader(f)}
        mean_ekf = sum(expected_largest_rms(GROWTH["ekf"], o) for o in PHASES.values()) / len(PHASES)
        self.assertAlmostEqual(float(pooled["ekf"]["mean"]), mean_ekf, places=5)
        self.assertEqual(int(pooled["batch"]["runs"]), len(PHASES))
        self.assertEqual(int(pooled["batch"]["pairs"]), len(PHASES))
        self.assertAlmostEqual(float(pooled["batch"]["ratio_of_means"]), ratio, places=5)
        self.assertAlmostEqual(float(pooled["batch"]["paired_ratio"]), ratio, places=5)
        with open(os.path.join(self.out, "results.md")) as f:
            self.assertIn("## Pooled over variants and seeds, against ekf", f.read())

    def test_report_shows_the_outage_plot(self):
        self.assertEqual(self.result.returncode, 0, self.result.stdout[-3000:])
        with open(os.path.join(self.out, "index.html")) as f:
            page = f.read()
        self.assertIn('src="plots/line_outage_error.png"', page)
        self.assertIn("Pooled over variants and seeds", page)
        images = re.findall(r'<img src="([^"]+)"', page)
        for src in images:
            with open(os.path.join(self.out, src), "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", src)


if __name__ == "__main__":
    unittest.main()
