#!/usr/bin/python3
"""Collects the jobs' status.json into the results table and the paired comparison.

  collect.py --manifest M.yaml --root REPO --out OUT

Writes OUT/results.csv, results.json, results.md (one row per (dataset,
estimator, variant, seed); columns manifest.RESULT_COLUMNS), OUT/comparison.csv
and comparison.md (compare_stats.paired), OUT/failed.json (failed jobs with
their logs). A job without status.json is a failure of the workflow itself
and is an error here.
"""
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_stats  # noqa: E402
import manifest  # noqa: E402

UNITS = {"drift_mean_pct": "%", "drift_std_pct": "%", "heading_rms_deg": "deg", "heading_max_deg": "deg",
         "final_pct": "%", "horizontal_rms_m": "m", "horizontal_max_m": "m", "distance_m": "m",
         "imu_samples": "", "wall_s": "s", "samples_per_s": "1/s"}


def fmt(x, metric=""):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    if metric in ("imu_samples", "samples_per_s"):
        return "%d" % round(x)
    if metric == "wall_s":
        return "%.2f" % x
    return "%.3f" % x if isinstance(x, float) else str(x)


def job_name(job):
    return "%s/%s/%s/seed_%s" % (job["dataset"], job["estimator"], job["variant"], job["seed"])


def read_rows(m, out):
    rows = []
    for job in manifest.jobs(m):
        path = os.path.join(manifest.job_dir(out, job), "status.json")
        with open(path) as f:
            st = json.load(f)
        row = dict(job)
        row["seed"] = "" if job["seed"] == manifest.NO_SEED else job["seed"]
        row["status"] = st["status"]
        for k in manifest.METRIC_COLUMNS:  # a failed run has no figures
            row[k] = st.get(k) if st["status"] == "ok" else None
        row["log"] = st.get("log", "")
        row["message"] = st.get("message", "")
        row["job"] = job_name(job)
        rows.append(row)
    return rows


def write_csv(path, rows, columns):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in columns})


def markdown_results(rows, metrics):
    head = ["dataset", "estimator", "variant", "seed", "status"] + [
        "%s [%s]" % (k, UNITS[k]) if UNITS[k] else k for k in metrics]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["dataset"], r["estimator"], r["variant"], r["seed"] or "-", r["status"]]
        cells += [fmt(r.get(k), k) for k in metrics]
        lines.append("| " + " | ".join(str(c) for c in cells) + " |")
    return "\n".join(lines) + "\n"


def markdown_comparison(comp):
    if not comp:
        return "(no estimator besides the reference)\n"
    lines = ["| dataset | estimator/variant | against | metric | seeds | mean ratio | 95 % interval |",
             "|---|---|---|---|---|---|---|"]
    for c in comp:
        ci = "n/a" if c["ci_low"] is None else "[%.3f, %.3f]" % (c["ci_low"], c["ci_high"])
        lines.append("| %s | %s/%s | %s | %s | %d | %s | %s |" % (
            c["dataset"], c["estimator"], c["variant"], c["reference"], c["metric"], c["n"],
            fmt(c["mean_ratio"]), ci))
    return "\n".join(lines) + "\n"


def markdown_failed(failed):
    if not failed:
        return ""
    lines = ["Failed jobs (%d): the others finished; see each log." % len(failed), ""]
    for f in failed:
        first = (f["message"].strip().splitlines() or [""])[-1]
        lines.append("- `%s`: %s (log: `%s`)" % (f["job"], first, f["log"]))
    return "\n".join(lines) + "\n"


def collect(m, out):
    rows = read_rows(m, out)
    write_csv(os.path.join(out, "results.csv"), rows, manifest.RESULT_COLUMNS)
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump([{k: r.get(k) for k in manifest.RESULT_COLUMNS + ["message"]} for r in rows], f, indent=1)
    c = m["compare"]
    comp = compare_stats.paired(rows, c["reference"], c["metrics"], c["resamples"], c["seed"])
    write_csv(os.path.join(out, "comparison.csv"), comp,
              ["dataset", "estimator", "variant", "reference", "metric", "n", "mean_ratio", "ci_low", "ci_high"])
    failed = [{"job": r["job"], "log": r["log"], "message": r["message"]} for r in rows if r["status"] != "ok"]
    with open(os.path.join(out, "failed.json"), "w") as f:
        json.dump(failed, f, indent=1)
    md = ["# Comparison results", "",
          "One row per (dataset, estimator, variant, seed); n/a: not defined for the run "
          "(e.g. the drift rate needs a route longer than its 100 m increment).", "",
          markdown_results(rows, m["metrics"]),
          "## Paired comparison against %s/%s" % c["reference"], "",
          "Mean over seeds of the per-seed ratio estimator / reference, with a "
          "bootstrap 95 %% interval (%d resamples, seed %d)." % (c["resamples"], c["seed"]), "",
          markdown_comparison(comp)]
    if failed:
        md += ["## Failed jobs", "", markdown_failed(failed)]
    with open(os.path.join(out, "results.md"), "w") as f:
        f.write("\n".join(md))
    with open(os.path.join(out, "comparison.md"), "w") as f:
        f.write(markdown_comparison(comp))
    return rows, comp, failed


def main():
    a, m = manifest.step_args(__doc__)
    collect(m, a.out)


if __name__ == "__main__":
    main()
