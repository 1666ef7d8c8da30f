"""Paired comparison of estimators per dataset (docs/workflow.md "Paired comparison"),
and the pooled table over variants and seeds (pooled(), "Pooled table").

For a dataset, a metric and an estimator/variant E against the reference R
(by default the EKF), the runs are paired by seed (same simulated data):
    r_s = metric(E, s) / metric(R, s)        for every seed s where both ran
                                              and metric(R, s) > 0,
the figure is the mean ratio over the seeds, and its 95 % interval is the
percentile bootstrap: B resamples of the seeds with replacement (numpy
Generator with a fixed seed, so the report is reproducible), the mean ratio
of each, the 2.5 and 97.5 percentiles. With one seed the interval is that
single ratio (n = 1 is reported; no spread can be estimated from it).
With the reference "R/*" each estimator/variant E/v is paired with R/v, the
reference estimator's run of the same variant (e.g. the same outage phase).
A ratio below 1 means E has the smaller error. A metric the reference has
on no seed of a dataset (n/a: e.g. the drift rate of a route shorter than
its increment) is left out for that dataset.
"""
import math

import numpy as np

CONFIDENCE = 0.95
SAME_VARIANT = "*"  # compare.reference "ekf/*": pair with the reference estimator's same variant


def _finite(x):
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def ratio_interval(ratios, resamples=2000, seed=20240101, confidence=CONFIDENCE):
    """(mean, low, high) of `ratios` with the percentile bootstrap; None for no ratio."""
    r = np.asarray([x for x in ratios], float)
    if r.size == 0:
        return None
    mean = float(r.mean())
    if r.size == 1:
        return mean, mean, mean
    rng = np.random.default_rng(seed)
    draws = rng.integers(0, r.size, size=(resamples, r.size))
    means = r[draws].mean(axis=1)
    alpha = (1.0 - confidence) / 2.0
    lo, hi = np.quantile(means, [alpha, 1.0 - alpha])
    return mean, float(lo), float(hi)


def paired(rows, reference, metrics, resamples=2000, seed=20240101):
    """Rows of the paired comparison.

    rows: dicts with dataset, estimator, variant, seed, status and the metrics
    (None for n/a). reference: (estimator, variant). Returns one dict per
    (dataset, estimator, variant != reference, metric) with n, mean_ratio,
    ci_low, ci_high (None when no seed pairs)."""
    ref_est, ref_var_given = reference
    by_key = {}
    for r in rows:
        if r.get("status") != "ok":
            continue
        by_key[(r["dataset"], r["estimator"], r["variant"], str(r["seed"]))] = r
    datasets = list(dict.fromkeys(r["dataset"] for r in rows))
    systems = list(dict.fromkeys((r["estimator"], r["variant"]) for r in rows))
    out = []
    for ds in datasets:
        seeds = list(dict.fromkeys(str(r["seed"]) for r in rows if r["dataset"] == ds))
        for est, var in systems:
            # "*": the reference estimator's run of the same variant (e.g. the same outage phase).
            ref_var = var if ref_var_given == SAME_VARIANT else ref_var_given
            if (est, var) == (ref_est, ref_var) or (ref_var_given == SAME_VARIANT and est == ref_est):
                continue
            if not any(r["dataset"] == ds and r["estimator"] == est and r["variant"] == var for r in rows):
                continue
            for metric in metrics:
                if not any(_finite(r.get(metric)) for k, r in by_key.items()
                           if k[0] == ds and k[1] == ref_est and k[2] == ref_var):
                    continue  # undefined for this dataset (e.g. a drift rate on a short route)
                ratios = []
                for s in seeds:
                    a = by_key.get((ds, est, var, s))
                    b = by_key.get((ds, ref_est, ref_var, s))
                    if a is None or b is None:
                        continue
                    x, y = a.get(metric), b.get(metric)
                    if _finite(x) and _finite(y) and y > 0:
                        ratios.append(x / y)
                ci = ratio_interval(ratios, resamples, seed)
                out.append({"dataset": ds, "estimator": est, "variant": var,
                            "reference": "%s/%s" % (ref_est, ref_var), "metric": metric,
                            "n": len(ratios),
                            "mean_ratio": ci[0] if ci else None,
                            "ci_low": ci[1] if ci else None,
                            "ci_high": ci[2] if ci else None})
    return out


def pooled(rows, reference, metrics, resamples=2000, seed=20240101):
    """Rows of the pooled table (docs/workflow.md "Pooled table"): per dataset, estimator and
    metric, the mean of the metric over every ok run of the estimator (all its variants and
    seeds; n runs), and against the reference estimator (a name):
        ratio_of_means = mean(E) / mean(R),
        paired: r_{v,s} = metric(E, v, s) / metric(R, v, s) for every variant v and seed s
                both ran with the same variant name (e.g. the same outage phase),
    their mean and bootstrap interval (ratio_interval; None when nothing pairs)."""
    ok = [r for r in rows if r.get("status") == "ok"]
    by_key = {(r["dataset"], r["estimator"], r["variant"], str(r["seed"])): r for r in ok}
    datasets = list(dict.fromkeys(r["dataset"] for r in rows))
    estimators = list(dict.fromkeys(r["estimator"] for r in rows))
    out = []
    for ds in datasets:
        for metric in metrics:
            def values(est):
                return [r[metric] for r in ok if r["dataset"] == ds and r["estimator"] == est
                        and _finite(r.get(metric))]
            ref_values = values(reference)
            ref_mean = float(np.mean(ref_values)) if ref_values else None
            for est in estimators:
                v = values(est)
                if not any(r["dataset"] == ds and r["estimator"] == est for r in rows):
                    continue
                mean = float(np.mean(v)) if v else None
                ratios = []
                for (d, e, var, s), r in by_key.items():
                    b = by_key.get((d, reference, var, s))
                    if d != ds or e != est or est == reference or b is None:
                        continue
                    x, y = r.get(metric), b.get(metric)
                    if _finite(x) and _finite(y) and y > 0:
                        ratios.append(x / y)
                ci = ratio_interval(ratios, resamples, seed)
                out.append({"dataset": ds, "estimator": est, "reference": reference, "metric": metric,
                            "runs": len(v), "mean": mean,
                            "ratio_of_means": (mean / ref_mean if mean is not None and ref_mean
                                               and est != reference else None),
                            "pairs": len(ratios), "paired_ratio": ci[0] if ci else None,
                            "ci_low": ci[1] if ci else None, "ci_high": ci[2] if ci else None})
    return out
