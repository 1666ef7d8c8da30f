"""Paired statistics of the comparison (workflow/scripts/compare_stats.py) on hand-built rows."""
import unittest

import numpy as np

import workflow_test_support  # noqa: F401  (puts workflow/scripts on sys.path)
import compare_stats


def row(dataset, est, seed, value, status="ok", variant="default", metric="final_pct"):
    return {"dataset": dataset, "estimator": est, "variant": variant, "seed": str(seed),
            "status": status, metric: value}


class RatioInterval(unittest.TestCase):
    def test_constant_ratio_gives_a_point_interval(self):
        mean, lo, hi = compare_stats.ratio_interval([0.5, 0.5, 0.5])
        self.assertAlmostEqual(mean, 0.5)
        self.assertAlmostEqual(lo, 0.5)
        self.assertAlmostEqual(hi, 0.5)

    def test_one_seed_and_no_seed(self):
        self.assertEqual(compare_stats.ratio_interval([1.25]), (1.25, 1.25, 1.25))
        self.assertIsNone(compare_stats.ratio_interval([]))

    def test_reproducible_with_the_fixed_seed(self):
        r = [0.8, 1.1, 0.95, 1.3, 0.7]
        self.assertEqual(compare_stats.ratio_interval(r, 500, seed=3), compare_stats.ratio_interval(r, 500, seed=3))
        self.assertNotEqual(compare_stats.ratio_interval(r, 500, seed=3)[1:],
                            compare_stats.ratio_interval(r, 500, seed=4)[1:])

    def test_interval_matches_the_normal_approximation_for_many_seeds(self):
        # The percentile bootstrap of a mean tends to mean +- 1.96 s / sqrt(n).
        rng = np.random.default_rng(11)
        r = rng.normal(1.0, 0.2, size=200)
        mean, lo, hi = compare_stats.ratio_interval(list(r), resamples=4000, seed=5)
        half = 1.959964 * r.std(ddof=1) / np.sqrt(r.size)
        self.assertAlmostEqual(mean, r.mean(), places=12)
        self.assertLess(abs((mean - lo) - half), 0.15 * half)
        self.assertLess(abs((hi - mean) - half), 0.15 * half)

    def test_interval_inside_the_range_of_the_ratios(self):
        r = [0.5, 1.0, 1.5, 0.9]
        mean, lo, hi = compare_stats.ratio_interval(r, 1000, seed=1)
        self.assertTrue(min(r) <= lo <= mean <= hi <= max(r))


class Paired(unittest.TestCase):
    def test_pairs_by_seed_and_skips_what_cannot_be_paired(self):
        rows = [row("a", "ekf", 1, 2.0), row("a", "ekf", 2, 4.0), row("a", "ekf", 3, 1.0),
                row("a", "ekf", 4, 0.0), row("a", "ekf", 5, 3.0),
                row("a", "sm", 1, 1.0), row("a", "sm", 2, 3.0),      # ratios 0.5, 0.75
                row("a", "sm", 3, 9.0, status="failed"),             # failed: not paired
                row("a", "sm", 4, 1.0),                              # reference 0: no ratio
                row("a", "sm", 5, None),                             # n/a: no ratio
                row("a", "sm", 6, 1.0)]                              # no reference run
        out = compare_stats.paired(rows, ("ekf", "default"), ["final_pct"], 1000, 7)
        self.assertEqual(len(out), 1)
        c = out[0]
        self.assertEqual((c["dataset"], c["estimator"], c["reference"], c["n"]), ("a", "sm", "ekf/default", 2))
        self.assertAlmostEqual(c["mean_ratio"], 0.625)
        self.assertTrue(0.5 <= c["ci_low"] <= 0.625 <= c["ci_high"] <= 0.75)

    def test_per_dataset_and_variant_and_never_the_reference_itself(self):
        rows = [row(ds, "ekf", s, 1.0 + s) for ds in ("a", "b") for s in (1, 2)]
        rows += [row(ds, "ekf", s, 2.0 * (1.0 + s), variant="15") for ds in ("a", "b") for s in (1, 2)]
        rows += [row("b", "batch", s, 0.5 * (1.0 + s)) for s in (1, 2)]
        out = compare_stats.paired(rows, ("ekf", "default"), ["final_pct"], 200, 1)
        got = {(c["dataset"], c["estimator"], c["variant"]): c for c in out}
        self.assertEqual(set(got), {("a", "ekf", "15"), ("b", "ekf", "15"), ("b", "batch", "default")})
        self.assertAlmostEqual(got[("a", "ekf", "15")]["mean_ratio"], 2.0)
        self.assertAlmostEqual(got[("b", "batch", "default")]["mean_ratio"], 0.5)

    def test_metric_undefined_for_the_reference_is_left_out(self):
        rows = [dict(row("a", "ekf", 1, 1.0), drift_mean_pct=None), dict(row("a", "sm", 1, 0.5), drift_mean_pct=0.3)]
        out = compare_stats.paired(rows, ("ekf", "default"), ["final_pct", "drift_mean_pct"])
        self.assertEqual([c["metric"] for c in out], ["final_pct"])

    def test_no_pair_gives_none(self):
        rows = [row("a", "ekf", 1, 1.0), row("a", "sm", 1, 1.0, status="failed")]
        c = compare_stats.paired(rows, ("ekf", "default"), ["final_pct"])[0]
        self.assertEqual(c["n"], 0)
        self.assertIsNone(c["mean_ratio"])
        self.assertIsNone(c["ci_low"])




class SameVariantAndPooled(unittest.TestCase):
    """compare.reference "R/*" and compare_stats.pooled: phases as variants, paired by phase and seed."""
    # Metric of (estimator, phase, seed): the batch a fixed factor of the EKF's run of the same
    # phase and seed; the phases differ (so pairing across phases would not give the factor).
    FACTOR = 0.4
    PHASE = {"p1": 1.0, "p2": 3.0}
    SEEDS = (1, 2, 3)

    def rows(self):
        out = []
        for phase, base in self.PHASE.items():
            for s in self.SEEDS:
                out.append(row("d", "ekf", s, base * s, variant=phase))
                out.append(row("d", "batch", s, self.FACTOR * base * s, variant=phase))
        return out

    def test_same_variant_reference_pairs_each_phase_with_its_own(self):
        comp = compare_stats.paired(self.rows(), ("ekf", compare_stats.SAME_VARIANT), ["final_pct"])
        self.assertEqual({(c["estimator"], c["variant"], c["reference"]) for c in comp},
                         {("batch", "p1", "ekf/p1"), ("batch", "p2", "ekf/p2")})
        for c in comp:
            self.assertEqual(c["n"], len(self.SEEDS))
            self.assertAlmostEqual(c["mean_ratio"], self.FACTOR)

    def test_pooled_means_and_ratios_over_phases_and_seeds(self):
        pooled = {p["estimator"]: p for p in compare_stats.pooled(self.rows(), "ekf", ["final_pct"])}
        values = [base * s for base in self.PHASE.values() for s in self.SEEDS]
        self.assertAlmostEqual(pooled["ekf"]["mean"], np.mean(values))
        self.assertEqual(pooled["ekf"]["runs"], len(values))
        self.assertIsNone(pooled["ekf"]["ratio_of_means"])  # the reference itself
        self.assertEqual(pooled["ekf"]["pairs"], 0)
        batch = pooled["batch"]
        self.assertAlmostEqual(batch["mean"], self.FACTOR * np.mean(values))
        self.assertAlmostEqual(batch["ratio_of_means"], self.FACTOR)
        self.assertEqual(batch["pairs"], len(values))
        self.assertAlmostEqual(batch["paired_ratio"], self.FACTOR)
        self.assertAlmostEqual(batch["ci_low"], self.FACTOR)

    def test_pooled_skips_failed_runs_and_unpaired_variants(self):
        rows = self.rows() + [row("d", "batch", 9, 5.0, variant="p3"), row("d", "ekf", 1, 7.0, variant="p3",
                                                                         status="failed")]
        batch = {p["estimator"]: p for p in compare_stats.pooled(rows, "ekf", ["final_pct"])}["batch"]
        self.assertEqual(batch["runs"], 2 * len(self.SEEDS) + 1)
        self.assertEqual(batch["pairs"], 2 * len(self.SEEDS))


if __name__ == "__main__":
    unittest.main()
