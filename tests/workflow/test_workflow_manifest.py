"""The manifest (workflow/scripts/manifest.py) and the derived configs (derive_config.py)."""
import os
import tempfile
import unittest

import yaml

from workflow_test_support import ROOT
import derive_config
import manifest


def write(dirname, name, text):
    path = os.path.join(dirname, name)
    with open(path, "w") as f:
        f.write(text)
    return path


class Manifest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="wheelins_manifest_")
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_default_manifest_compares_ekf_smoother_batch_on_two_datasets(self):
        m = manifest.load(os.path.join(ROOT, "config", "compare.yaml"), ROOT)
        self.assertGreaterEqual(len(m["datasets"]), 2)
        for est in ("ekf", "smoother", "batch"):
            self.assertIn(est, m["estimators"])
        jobs = manifest.jobs(m)
        expected = sum(len(d["seeds"]) for d in m["datasets"].values()) * sum(
            len(e["variants"]) for e in m["estimators"].values())
        self.assertEqual(len(jobs), expected)
        self.assertEqual(len({tuple(sorted(j.items())) for j in jobs}), len(jobs))
        self.assertEqual(m["compare"]["reference"], ("ekf", "default"))

    def test_variants_merge_over_the_estimator_overrides(self):
        path = write(self.dir, "m.yaml", """
datasets: {smoke: {bundled: smoke}}
estimators:
  ekf:
    overrides: {ekf: {gating: false, stationary: {zupt: false}}}
    variants:
      21-state: {}
      9-state: {ekf: {state_dim: 9, stationary: {zihr: false}}}
""")
        m = manifest.load(path, ROOT)
        v = m["estimators"]["ekf"]["variants"]
        self.assertEqual(v["21-state"], {"ekf": {"gating": False, "stationary": {"zupt": False}}})
        self.assertEqual(v["9-state"], {"ekf": {"gating": False, "state_dim": 9,
                                                "stationary": {"zupt": False, "zihr": False}}})
        # No seeds given: the definition's own seed.
        with open(os.path.join(ROOT, "data", "smoke", "simulation.yaml")) as f:
            self.assertEqual(m["datasets"]["smoke"]["seeds"], [str(yaml.safe_load(f)["seed"])])
        self.assertEqual(m["compare"]["reference"], ("ekf", "21-state"))

    def test_config_datasets_skip_estimators_without_their_input(self):
        cfg = write(self.dir, "trial.yaml", "imu: {path: imu.bin}\n")
        path = write(self.dir, "m.yaml", """
datasets: {trial: {configs: {wheel: %s}}}
estimators: {ekf: {input: wheel}, odo_ins: {run: ekf, input: body}}
""" % cfg)
        m = manifest.load(path, ROOT)
        self.assertEqual(manifest.jobs(m), [{"dataset": "trial", "estimator": "ekf", "variant": "default",
                                             "seed": manifest.NO_SEED}])
        self.assertEqual(manifest.skipped(m), [("trial", "odo_ins")])
        self.assertEqual(manifest.base_config(m, "out", "trial", "ekf", manifest.NO_SEED), cfg)

    def test_a_runs_threads_are_the_smoothers_threads_and_one_for_the_ekf(self):
        path = write(self.dir, "t.yaml", """
datasets: {smoke: {bundled: smoke}}
estimators:
  ekf: {overrides: {smoother: {threads: 4}}}     # the EKF reads no smoother.threads
  batch:
    overrides: {smoother: {threads: 3}}
    variants: {default: {}, two: {smoother: {threads: 2}}}
  smoother: {}
""")
        m = manifest.load(path, ROOT)
        self.assertEqual(manifest.threads(m, "ekf", "default"), 1)
        self.assertEqual(manifest.threads(m, "batch", "default"), 3)
        self.assertEqual(manifest.threads(m, "batch", "two"), 2)
        self.assertEqual(manifest.threads(m, "smoother", "default"), 1)

    def test_errors_name_the_file_and_the_key(self):
        cases = {
            "datasets: {smoke: {bundled: smoke, seed: [1]}}\nestimators: {ekf: {}}\n": "datasets.smoke.seed",
            "datasets: {smoke: {bundled: smoke, seeds: [1.5]}}\nestimators: {ekf: {}}\n": "datasets.smoke.seeds",
            "datasets: {smoke: {bundled: nosuch}}\nestimators: {ekf: {}}\n": "datasets.smoke",
            "datasets: {smoke: {bundled: smoke}}\nestimators: {ekf: {input: wheels}}\n": "estimators.ekf.input",
            "datasets: {smoke: {bundled: smoke}}\nestimators: {ekf: {}}\ncompare: {reference: kf}\n":
                "compare.reference",
            "datasets: {smoke: {bundled: smoke}}\nestimators: {ekf: {}}\nmetrics: [speed]\n": "metrics",
            "datasets: {smoke: {bundled: smoke}}\n": "estimators",
            "datasets: {smoke: {bundled: smoke}}\nestimators: {ekf: {}}\noutput_dir: x\n": "output_dir",
            "datasets: {smoke: {bundled: smoke}}\nestimators: {ekf: {}}\npooled: {reference: kf, metrics: [wall_s]}\n":
                "pooled.reference",
            "datasets: {smoke: {bundled: smoke}}\nestimators: {ekf: {}}\npooled: {metrics: [speed]}\n":
                "pooled.metrics",
            "datasets: {smoke: {bundled: smoke}}\nestimators: {ekf: {}}\npooled: {reference: ekf}\n":
                "pooled.metrics",
            "datasets: {smoke: {bundled: smoke}}\nestimators: {batch: {variants: {t: {smoother: {threads: 0}}}}}\n":
                "estimators.batch.variants.t.smoother.threads",
        }
        for text, key in cases.items():
            path = write(self.dir, "bad.yaml", text)
            with self.assertRaises(manifest.ManifestError, msg=text) as ctx:
                manifest.load(path, ROOT)
            self.assertIn(path, str(ctx.exception))
            self.assertIn("key " + key, str(ctx.exception))
        with self.assertRaises(manifest.ManifestError):
            manifest.load(os.path.join(self.dir, "missing.yaml"), ROOT)


class DerivedConfig(unittest.TestCase):
    def test_paths_made_absolute_and_overrides_merged(self):
        with tempfile.TemporaryDirectory(prefix="wheelins_derive_") as d:
            os.makedirs(os.path.join(d, "data"))
            base = write(os.path.join(d, "data"), "run.yaml", """
imu: {path: imu.bin, rate: 200}
truth: {path: /abs/truth.txt}
ekf: {state_dim: 21, gating: true}
installation: {wheel_radius: 0.1, C_w0_b: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}
""")
            out = os.path.join(d, "job", "config.yaml")
            derive_config.write(base, {"ekf": {"state_dim": 15}, "updates": {"interval": 1.0}}, out)
            with open(out) as f:
                cfg = yaml.safe_load(f)
            self.assertEqual(cfg["imu"]["path"], os.path.join(d, "data", "imu.bin"))
            self.assertEqual(cfg["truth"]["path"], "/abs/truth.txt")
            self.assertEqual(cfg["ekf"], {"state_dim": 15, "gating": True})
            self.assertEqual(cfg["updates"], {"interval": 1.0})
            self.assertEqual(cfg["installation"]["C_w0_b"][1], [0, 1, 0])
            # The original layout's top-level *path keys too.
            orig = write(os.path.join(d, "data"), "orig.yaml", "imupath: imu.bin\noutputpath: ./out\n")
            cfg = derive_config.derive(orig, {})
            self.assertEqual(cfg["imupath"], os.path.join(d, "data", "imu.bin"))
            self.assertEqual(cfg["outputpath"], os.path.join(d, "data", "out"))


if __name__ == "__main__":
    unittest.main()
