#!/usr/bin/python3
"""OUT/index.html: the results table, the paired comparison, the pooled table (a manifest
with a pooled section), failed jobs, the plots (with the GNSS-outage error plot of a dataset
whose runs had outages).

  report_html.py --manifest M.yaml --root REPO --out OUT

Self-contained HTML (no script, no external resource); images are the PNGs
of OUT/plots/ by relative path, each checked to exist.
"""
import csv
import datetime
import html
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import collect  # noqa: E402
import manifest  # noqa: E402

STYLE = """
body { font-family: sans-serif; margin: 1.5em; color: #222; max-width: 1300px; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em 0; font-size: 13px; }
th, td { border: 1px solid #bbb; padding: 3px 7px; text-align: right; }
th { background: #eee; } td.t { text-align: left; }
tr.failed td { background: #fde8e8; }
tr.events td { background: #fff6d6; }
.better { color: #176117; font-weight: bold; } .worse { color: #9c1c1c; }
img { max-width: 100%; border: 1px solid #ddd; margin: 4px 0; }
.wide { grid-column: 1 / -1; }
.grid { display: grid; grid-template-columns: repeat(auto-fit, minmax(520px, 1fr)); gap: 10px; }
code { background: #f3f3f3; padding: 0 3px; }
"""


def esc(x):
    return html.escape(str(x))


def results_table(rows, metrics, out_dir):
    head = ["dataset", "estimator", "variant", "seed", "status"] + [
        "%s [%s]" % (k, collect.UNITS[k]) if collect.UNITS[k] else k for k in metrics] + ["events"]
    out = ["<table><tr>" + "".join("<th>%s</th>" % esc(h) for h in head) + "</tr>"]
    for r in rows:
        cls = ' class="failed"' if r["status"] != "ok" else (' class="events"' if r.get("events_total") else "")
        cells = ['<td class="t">%s</td>' % esc(r[k] or "-") for k in ("dataset", "estimator", "variant", "seed")]
        status = esc(collect.status_cell(r)) if r["status"] == "ok" else '%s (<a href="%s">log</a>)' % (
            esc(r["status"]), esc(os.path.relpath(r["log"], out_dir)) if r["log"] else "")
        cells.append('<td class="t">%s</td>' % status)
        cells += ["<td>%s</td>" % esc(collect.fmt(r.get(k), k)) for k in metrics]
        events = esc(r.get("events") or "n/a")
        if r.get("events_total") and r.get("events_file"):
            events = '<a href="%s">%s</a>' % (esc(os.path.relpath(r["events_file"], out_dir)), events)
        cells.append('<td class="t">%s</td>' % events)
        out.append("<tr%s>%s</tr>" % (cls, "".join(cells)))
    return "\n".join(out) + "</table>"


def events_section(rows, out_dir):
    """The runs with events and their first events with times ("" when none)."""
    with_events = [r for r in rows if r.get("events_total")]
    if not with_events:
        return ""
    parts = ["<h2>Runs with events</h2>",
             "<p>Runs marked %s (highlighted) reported events (%d of %d runs): IMU gaps, EKF divergences, "
             "re-acquisitions, window restarts, graph splits. The first ones with their times; all of them "
             "in the run's events.csv and summary.txt.</p><ul>" % (
                 esc(collect.EVENT_MARK), len(with_events), len(rows))]
    for r in with_events:
        items = "".join("<li>%s</li>" % esc(e) for e in collect.event_lines(r))
        more = r["events_total"] - len(r.get("events_list") or [])
        if more > 0:
            items += "<li>... %d more</li>" % more
        parts.append('<li><code>%s</code>: %s (<a href="%s">events.csv</a>)<ul>%s</ul></li>' % (
            esc(r.get("job", "")), esc(r["events"]), esc(os.path.relpath(r["events_file"], out_dir)), items))
    parts.append("</ul>")
    return "\n".join(parts)


def shown_path(path, root):
    rel = os.path.relpath(os.path.abspath(path), root)
    return os.path.abspath(path) if rel.startswith("..") else rel


def comparison_table(comp):
    if not comp:
        return "<p>No estimator besides the reference.</p>"
    out = ["<table><tr><th>dataset</th><th>estimator/variant</th><th>against</th><th>metric</th>"
           "<th>seeds</th><th>mean ratio</th><th>95 % interval</th></tr>"]
    for c in comp:
        ratio = collect.fmt(c["mean_ratio"])
        cls = ""
        if c["ci_high"] is not None and c["n"] > 1:
            cls = "better" if c["ci_high"] < 1 else ("worse" if c["ci_low"] > 1 else "")
        ci = "n/a" if c["ci_low"] is None else "[%.3f, %.3f]" % (c["ci_low"], c["ci_high"])
        out.append('<tr><td class="t">%s</td><td class="t">%s/%s</td><td class="t">%s</td><td class="t">%s</td>'
                   '<td>%d</td><td class="%s">%s</td><td>%s</td></tr>' % (
                       esc(c["dataset"]), esc(c["estimator"]), esc(c["variant"]), esc(c["reference"]),
                       esc(c["metric"]), c["n"], cls, esc(ratio), esc(ci)))
    return "\n".join(out) + "</table>"


def pooled_table(out_dir):
    """The pooled table of OUT/pooled.csv (collect.py), "" when it has no rows."""
    with open(os.path.join(out_dir, "pooled.csv")) as f:
        pooled = list(csv.DictReader(f))
    if not pooled:
        return ""
    num = lambda x: float(x) if x else None  # noqa: E731
    out = ["<h2>Pooled over variants and seeds, against %s</h2>" % esc(pooled[0]["reference"]),
           "<p>Per estimator the mean over all its runs (every variant and seed), the ratio of that mean "
           "to the reference's, and the mean of the ratios paired by variant and seed (bootstrap 95 % "
           "interval).</p>", "<table><tr><th>dataset</th><th>estimator</th><th>metric</th><th>runs</th>"
           "<th>mean</th><th>ratio of means</th><th>pairs</th><th>mean paired ratio</th>"
           "<th>95 % interval</th></tr>"]
    for p in pooled:
        ci = "n/a" if not p["ci_low"] else "[%.3f, %.3f]" % (num(p["ci_low"]), num(p["ci_high"]))
        out.append('<tr><td class="t">%s</td><td class="t">%s</td><td class="t">%s [%s]</td><td>%s</td>'
                   '<td>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td></tr>' % (
                       esc(p["dataset"]), esc(p["estimator"]), esc(p["metric"]),
                       esc(collect.UNITS.get(p["metric"], "")), esc(p["runs"]), esc(collect.fmt(num(p["mean"]))),
                       esc(collect.fmt(num(p["ratio_of_means"]))), esc(p["pairs"]),
                       esc(collect.fmt(num(p["paired_ratio"]))), esc(ci)))
    return "\n".join(out) + "</table>"


def img(out, rel, alt, wide=False):
    if not os.path.isfile(os.path.join(out, rel)):
        raise SystemExit("report_html: plot %s is missing" % os.path.join(out, rel))
    return '<div%s><img src="%s" alt="%s"></div>' % (' class="wide"' if wide else "", esc(rel), esc(alt))



def main():
    a, m = manifest.step_args(__doc__)
    with open(os.path.join(a.out, "results.json")) as f:
        rows = json.load(f)
    comp = []
    with open(os.path.join(a.out, "comparison.csv")) as f:
        for c in csv.DictReader(f):
            for k in ("mean_ratio", "ci_low", "ci_high"):
                c[k] = float(c[k]) if c[k] else None
            c["n"] = int(c["n"])
            comp.append(c)
    with open(os.path.join(a.out, "failed.json")) as f:
        failed = json.load(f)
    ref = "%s/%s" % m["compare"]["reference"]
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>wheelins comparison</title>",
             "<style>%s</style></head><body>" % STYLE,
             "<h1>wheelins comparison</h1>",
             "<p>Manifest <code>%s</code>, %d jobs (%d failed), written %s UTC. "
             "Tables: <a href='results.csv'>results.csv</a>, <a href='results.json'>results.json</a>, "
             "<a href='results.md'>results.md</a>, <a href='comparison.csv'>comparison.csv</a>.</p>" % (
                 esc(shown_path(a.manifest, a.root)), len(rows), len(failed),
                 datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M")),
             "<h2>Results</h2>", "<p>One row per (dataset, estimator, variant, seed); n/a: not defined "
             "for the run (the drift rate needs a route longer than its 100 m increment).</p>",
             results_table(rows, m["metrics"], a.out), events_section(rows, a.out)]
    if failed:
        parts.append("<h2>Failed jobs</h2><ul>")
        for f in failed:
            last = (f["message"].strip().splitlines() or [""])[-1]
            parts.append("<li><code>%s</code>: %s (<a href='%s'>log</a>)</li>" % (
                esc(f["job"]), esc(last), esc(os.path.relpath(f["log"], a.out))))
        parts.append("</ul>")
    parts += ["<h2>Paired comparison against %s</h2>" % esc(ref),
              "<p>Mean over seeds of the per-seed ratio estimator / reference (same simulated data), "
              "bootstrap 95 %% interval (%d resamples, fixed seed %d). Green: the whole interval is "
              "below 1 (smaller error); red: above 1.</p>" % (m["compare"]["resamples"], m["compare"]["seed"]),
              comparison_table(comp), pooled_table(a.out), "<h2>Errors and run time</h2><div class='grid'>",
              img(a.out, "plots/metrics.png", "metrics per estimator", wide=True),
              img(a.out, "plots/runtime.png", "run time", wide=True), "</div>"]
    for ds in m["datasets"]:
        parts.append("<h2>%s</h2><div class='grid'>" % esc(ds))
        for kind, alt in (("trajectory", "trajectories"), ("horizontal_error", "horizontal error"),
                          ("heading_error", "heading error")):
            parts.append(img(a.out, "plots/%s_%s.png" % (ds, kind), "%s %s" % (ds, alt)))
        parts.append("</div>")
        parts.append(img(a.out, "plots/%s_imu_errors.png" % ds, "%s gyro bias and scale" % ds))
        if any(r["dataset"] == ds and r.get("outages") for r in rows):
            parts.append("<p>Horizontal error over time in the GNSS outages (shaded; the estimate not "
                         "aligned, as the outages are scored), one panel per outage schedule.</p>")
            parts.append(img(a.out, "plots/%s_outage_error.png" % ds, "%s horizontal error in GNSS outages" % ds))
    parts.append("</body></html>")
    with open(os.path.join(a.out, "index.html"), "w") as f:
        f.write("\n".join(parts) + "\n")


if __name__ == "__main__":
    main()
