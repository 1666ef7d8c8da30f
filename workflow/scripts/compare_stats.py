"""Paired comparison of estimators per dataset (docs/workflow.md "Paired comparison").

For a dataset, a metric and an estimator/variant E against the reference R
(by default the EKF), the runs are paired by seed (same simulated data):
    r_s = metric(E, s) / metric(R, s)        for every seed s where both ran
                                              and metric(R, s) > 0,
the figure is the mean ratio over the seeds, and its 95 % interval is the
percentile bootstrap: B resamples of the seeds with replacement (numpy
Generator with a fixed seed, so the report is reproducible), the mean ratio
of each, the 2.5 and 97.5 percentiles. With one seed the interval is that
single ratio (n = 1 is reported; no spread can be estimated from it).
A ratio below 1 means E has the smaller error. A metric the reference has
on no seed of a dataset (n/a: e.g. the drift rate of a route shorter than
its increment) is left out for that dataset.
"""
import math

import numpy as np

CONFIDENCE = 0.95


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
    ref_est, ref_var = reference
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
            if (est, var) == (ref_est, ref_var):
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
