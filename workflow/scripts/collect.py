#!/usr/bin/python3
"""Collects the jobs' status.json into the results table and the paired comparison.

  collect.py --manifest M.yaml --root REPO --out OUT

Writes OUT/results.csv, results.json, results.md (one row per (dataset,
estimator, variant, seed); columns manifest.RESULT_COLUMNS; a run that reported
events, i.e. IMU gaps, divergences, re-acquisitions, window restarts or graph
splits, has them counted by kind in the events column and is marked
EVENT_MARK in the status column of results.md / index.html, which list the
first ones with their times), OUT/comparison.csv
and comparison.md (compare_stats.paired), OUT/pooled.csv (compare_stats.pooled, of
the manifest's pooled section; only the header without one), OUT/failed.json (failed jobs with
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
UNIT_SUFFIXES = (("_pct", "%"), ("_deg", "deg"), ("_m", "m"))
UNITS.update({c: next((u for sfx, u in UNIT_SUFFIXES if c.endswith(sfx)), "")
              for c in manifest.OUTAGE_COLUMNS})
POOLED_COLUMNS = ["dataset", "estimator", "reference", "metric", "runs", "mean", "ratio_of_means", "pairs",
                  "paired_ratio", "ci_low", "ci_high"]


EVENT_MARK = "*"


def events_text(counts):
    """The events column: "1 gap, 1 reacquisition", "none", or None (unknown)."""
    if counts is None:
        return None
    parts = ["%d %s" % (counts[k], k) for k in manifest.EVENT_KINDS if counts.get(k)]
    return ", ".join(parts) if parts else "none"


def status_cell(r):
    """The status as shown in the tables: marked when the run reported events."""
    return r["status"] + (" " + EVENT_MARK if r.get("events_total") else "")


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
        row["events_total"] = st.get("events_total")
        row["events"] = events_text(st.get("event_counts"))
        row["event_counts"] = st.get("event_counts")
        row["events_list"] = st.get("events_list") or []
        row["events_file"] = st.get("events_file", "")
        row["outages"] = st.get("outages") or []  # [[start, end], ...] [s] (run_job.py)
        row["log"] = st.get("log", "")
        for k in manifest.PROVENANCE_COLUMNS:  # a failed run has them too (None: an older run_job.py)
            row[k] = st.get(k)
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
        "%s [%s]" % (k, UNITS[k]) if UNITS[k] else k for k in metrics] + ["events"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["dataset"], r["estimator"], r["variant"], r["seed"] or "-", status_cell(r)]
        cells += [fmt(r.get(k), k) for k in metrics]
        cells.append(r.get("events") or "n/a")
        lines.append("| " + " | ".join(str(c) for c in cells) + " |")
    return "\n".join(lines) + "\n"


def event_lines(r):
    """The first events of a run with their times, one string each."""
    return ["t = %.3f s %s: %s" % (e["t_s"], e["kind"], e["detail"]) for e in r.get("events_list") or []]


def markdown_events(rows):
    with_events = [r for r in rows if r.get("events_total")]
    if not with_events:
        return ""
    lines = ["Runs marked %s reported events (%d of %d runs): IMU gaps, EKF divergences, re-acquisitions, "
             "window restarts, graph splits; the first ones with their times, all of them in the run's "
             "events.csv and summary.txt." % (EVENT_MARK, len(with_events), len(rows)), ""]
    for r in with_events:
        lines.append("- `%s`: %s (`%s`)" % (r["job"], r["events"], r["events_file"]))
        for e in event_lines(r):
            lines.append("  - %s" % e)
        if r["events_total"] > len(r["events_list"]):
            lines.append("  - ... %d more" % (r["events_total"] - len(r["events_list"])))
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


def markdown_pooled(pooled):
    lines = ["| dataset | estimator | metric | runs | mean | ratio of means | pairs | mean paired ratio "
             "| 95 % interval |", "|---|---|---|---|---|---|---|---|---|"]
    for p in pooled:
        ci = "n/a" if p["ci_low"] is None else "[%.3f, %.3f]" % (p["ci_low"], p["ci_high"])
        lines.append("| %s | %s | %s [%s] | %d | %s | %s | %d | %s | %s |" % (
            p["dataset"], p["estimator"], p["metric"], UNITS[p["metric"]], p["runs"], fmt(p["mean"]),
            fmt(p["ratio_of_means"]), p["pairs"], fmt(p["paired_ratio"]), ci))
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
        json.dump([{k: r.get(k) for k in manifest.RESULT_COLUMNS +
                     ["job", "message", "event_counts", "events_list", "events_file", "outages"]} for r in rows],
                  f, indent=1)
    c = m["compare"]
    comp = compare_stats.paired(rows, c["reference"], c["metrics"], c["resamples"], c["seed"])
    write_csv(os.path.join(out, "comparison.csv"), comp,
              ["dataset", "estimator", "variant", "reference", "metric", "n", "mean_ratio", "ci_low", "ci_high"])
    pl = m.get("pooled")
    pooled = compare_stats.pooled(rows, pl["reference"], pl["metrics"], c["resamples"], c["seed"]) if pl else []
    write_csv(os.path.join(out, "pooled.csv"), pooled, POOLED_COLUMNS)
    failed = [{"job": r["job"], "log": r["log"], "message": r["message"]} for r in rows if r["status"] != "ok"]
    with open(os.path.join(out, "failed.json"), "w") as f:
        json.dump(failed, f, indent=1)
    md = ["# Comparison results", "",
          "One row per (dataset, estimator, variant, seed); n/a: not defined for the run "
          "(e.g. the drift rate needs a route longer than its 100 m increment).", "",
          markdown_results(rows, m["metrics"])]
    if any(r.get("events_total") for r in rows):
        md += ["## Runs with events", "", markdown_events(rows)]
    md += ["## Paired comparison against %s/%s" % c["reference"], "",
          "Mean over seeds of the per-seed ratio estimator / reference, with a "
          "bootstrap 95 %% interval (%d resamples, seed %d)." % (c["resamples"], c["seed"]), "",
          markdown_comparison(comp)]
    if pl:
        md += ["## Pooled over variants and seeds, against %s" % pl["reference"], "",
               "Per estimator the mean over all its runs (every variant and seed), the ratio of that "
               "mean to %s's, and the mean of the ratios paired by variant and seed, with a bootstrap "
               "95 %% interval." % pl["reference"], "", markdown_pooled(pooled)]
    if failed:
        md += ["## Failed jobs", "", markdown_failed(failed)]
    with open(os.path.join(out, "results.md"), "w") as f:
        f.write("\n".join(md))
    with open(os.path.join(out, "comparison.md"), "w") as f:
        f.write(markdown_comparison(comp))
    return rows, comp, failed, pooled


def main():
    a, m = manifest.step_args(__doc__)
    collect(m, a.out)


if __name__ == "__main__":
    main()
