#!/usr/bin/python3
"""The docs' tables that the workflow produces, as generated files (docs/workflow.md "Doc tables").

  doc_tables.py              rewrite every generated table in docs/ from its committed results
  doc_tables.py --check      exit 1, naming the doc and the table, when a committed table is not
                             what its committed results produce (tests/workflow/test_workflow_doc_tables.py)
  doc_tables.py --run [NAME ...] [--build DIR]
                             first run each table's manifest through the workflow (Snakemake,
                             --cores 2 --keep-going, into out/doc_tables/<name>), commit-ready:
                             its results.csv is copied to the table's results file; then rewrite

A table lives in its doc between the lines
    <!-- generated: NAME (workflow/scripts/doc_tables.py, from RESULTS) -->
    <!-- end generated: NAME -->
and is made from RESULTS, the workflow's results.csv of the table's manifest
(docs/results/<name>.csv, committed, with every row's provenance: commit,
config_sha256, cores, threads). The paired ratios are recomputed from the
rows with compare_stats.paired and the manifest's compare section, so a
table depends on nothing but its results file and its manifest.

TABLES lists the tables: name, manifest, doc, and the function that renders
the rows into Markdown.
"""
import argparse
import csv
import os
import shutil
import subprocess
import sys
import textwrap

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_stats  # noqa: E402
import manifest  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RESULTS_DIR = "docs/results"
RUN_OUT = "out/doc_tables"
BEGIN = "<!-- generated: %s (workflow/scripts/doc_tables.py, from %s) -->"
END = "<!-- end generated: %s -->"
DOC_WIDTH = 76  # the docs' prose lines


class TableError(ValueError):
    """A generated table's problem, naming the file (and the line or table)."""


def read_results(path):
    """results.csv rows with the metrics as floats (None: n/a, an empty cell)."""
    if not os.path.isfile(path):
        raise TableError("%s: results file not found (doc_tables.py --run makes it)" % path)
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in manifest.RESULT_COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise TableError("%s: line 1: missing columns %s" % (path, ", ".join(missing)))
        rows = []
        for n, r in enumerate(reader, start=2):
            for c in manifest.METRIC_COLUMNS:
                try:
                    r[c] = float(r[c]) if r[c] != "" else None
                except ValueError:
                    raise TableError("%s: line %d: column %s: %r is not a number" % (path, n, c, r[c]))
            rows.append(r)
    return rows


def mean_over_seeds(rows, dataset, estimator, variant, metric):
    xs = [r[metric] for r in rows if (r["dataset"], r["estimator"], r["variant"]) == (dataset, estimator, variant)
          and r["status"] == "ok" and r[metric] is not None]
    return sum(xs) / len(xs) if xs else None


def fmt(x, with_interval=None):
    if x is None:
        return "n/a"
    if with_interval is None:
        return "%.3f" % x
    return "%.3f [%.3f, %.3f]" % (x, with_interval[0], with_interval[1])


def markdown_row(cells):
    """| a | b |  |  with an empty cell as "| |"."""
    return "|" + "|".join(" %s " % c if c else " " for c in cells) + "|"


def decisions_table(rows, m):
    """docs/smoother.md "Decisions": shared against own decisions (config/decisions.yaml). Per route
    and estimator/variant the mean over the seeds of the drift MEAN, the vehicle heading RMS and the
    final error; for `own` the paired ratio to `shared` of the drift and the heading: the batch's
    against batch/shared, the reference, with its bootstrap interval; the window's as the ratio of
    its two ratios to batch/shared (window/own over window/shared)."""
    c = m["compare"]
    ratio_metrics = ("drift_mean_pct", "heading_rms_deg")
    comp = {(x["dataset"], x["estimator"], x["variant"], x["metric"]): x
            for x in compare_stats.paired(rows, c["reference"], list(ratio_metrics), c["resamples"], c["seed"])}
    label = {"ekf": "EKF", "batch": "batch", "smoother": "window"}
    lines = ["| route | estimator | drift MEAN % | heading RMS deg | final % | own / shared drift "
             "| own / shared heading |", "|---|---|---|---|---|---|---|"]
    notes = []
    for ds in m["datasets"]:
        for est, e in m["estimators"].items():
            for var in e["variants"]:
                name = label.get(est, est) + ("" if var == "default" else ", " + var)
                cells = [fmt(mean_over_seeds(rows, ds, est, var, k))
                         for k in ("drift_mean_pct", "heading_rms_deg", "final_pct")]
                ratios = ["", ""]
                if var == "own":
                    for i, k in enumerate(ratio_metrics):
                        own = comp.get((ds, est, "own", k))
                        if (est, "shared") == c["reference"]:
                            ratios[i] = fmt(own and own["mean_ratio"], own and (own["ci_low"], own["ci_high"]))
                        else:
                            shared = comp.get((ds, est, "shared", k))
                            ratios[i] = (fmt(own["mean_ratio"] / shared["mean_ratio"])
                                         if own and shared and own["mean_ratio"] is not None
                                         and shared["mean_ratio"] else "n/a")
                    if (est, "shared") != c["reference"]:
                        notes.append("%s / %s on %s" % (
                            fmt((comp.get((ds, est, "own", ratio_metrics[0])) or {}).get("mean_ratio")),
                            fmt((comp.get((ds, est, "shared", ratio_metrics[0])) or {}).get("mean_ratio")), ds))
                lines.append(markdown_row([ds, name] + cells + ratios))
    ref = "%s/%s" % c["reference"]
    if notes:
        lines += ["", textwrap.fill("(The window rows' own/shared ratios are those of their ratios to %s; "
                                    "of the drift, own / shared: %s.)" % (ref, ", ".join(notes)), DOC_WIDTH)]
    return "\n".join(lines)


# name -> (manifest, doc, render(rows, checked manifest) -> Markdown)
TABLES = {
    "decisions": ("config/decisions.yaml", "docs/smoother.md", decisions_table),
}


def results_path(name):
    return os.path.join(RESULTS_DIR, name + ".csv")


def render(root, name):
    mpath, _, fn = TABLES[name]
    m = manifest.load(os.path.join(root, mpath), root)
    return fn(read_results(os.path.join(root, results_path(name))), m)


def replace_block(text, doc, name, table):
    """`text` (the doc) with the generated block of `name` holding `table`."""
    begin, end = BEGIN % (name, results_path(name)), END % name
    if text.count(begin) != 1 or text.count(end) != 1:
        raise TableError("%s: expected one line %r and one line %r" % (doc, begin, end))
    head, rest = text.split(begin + "\n", 1)
    _, tail = rest.split(end, 1)
    return head + begin + "\n" + table + "\n" + end + tail


def update(root, names, check):
    """Rewrites (or, with `check`, compares) the tables; returns the problems found."""
    problems = []
    for name in names:
        _, doc, _ = TABLES[name]
        path = os.path.join(root, doc)
        with open(path) as f:
            text = f.read()
        new = replace_block(text, doc, name, render(root, name))
        if new == text:
            continue
        if check:
            problems.append("%s: table %s is not what %s produces (run workflow/scripts/doc_tables.py)"
                            % (doc, name, results_path(name)))
        else:
            with open(path, "w") as f:
                f.write(new)
            print("doc_tables: %s: table %s rewritten" % (doc, name))
    return problems


def run(root, name, python, build):
    """Runs the table's manifest through the workflow and copies its results.csv into RESULTS_DIR."""
    mpath = TABLES[name][0]
    out = os.path.join(root, RUN_OUT, name)
    cmd = ["snakemake", "-s", os.path.join(root, "workflow", "Snakefile"), "--cores", "2", "--keep-going",
           "--rerun-incomplete",
           "--directory", root, "--config", "manifest=" + os.path.join(root, mpath), "out=" + out,
           "python=" + python, "build=" + os.path.abspath(build)]
    print("doc_tables: %s" % " ".join(cmd), flush=True)
    rc = subprocess.call(cmd)
    if rc != 0:
        raise TableError("%s: the workflow failed (exit %d); see above and %s/results.md" % (mpath, rc, out))
    shutil.copyfile(os.path.join(out, "results.csv"), os.path.join(root, results_path(name)))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--check", action="store_true", help="compare only; exit 1 on a difference")
    p.add_argument("--run", nargs="*", metavar="NAME", help="run the manifests first (all without a NAME)")
    p.add_argument("--root", default=ROOT, help="the repository")
    p.add_argument("--build", default=os.path.join(ROOT, "build", "release"), help="the build with the apps (--run)")
    a = p.parse_args(argv)
    try:
        if a.run is not None:
            for name in a.run or list(TABLES):
                if name not in TABLES:
                    raise TableError("--run: no table %r (one of %s)" % (name, ", ".join(TABLES)))
                run(a.root, name, sys.executable, a.build)
        problems = update(a.root, list(TABLES), a.check)
    except (TableError, manifest.ManifestError) as e:
        print("doc_tables: %s" % e, file=sys.stderr)
        return 2
    for x in problems:
        print("doc_tables: %s" % x, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
