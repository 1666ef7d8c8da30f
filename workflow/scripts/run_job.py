#!/usr/bin/python3
"""One job of the comparison workflow: derive the config, run wheelins_run,
score, write status.json (the plotted series are the next step, series.py).

  run_job.py --job smoke/ekf/default/seed_7 --base-config B.yaml --overrides JSON
             --estimator ekf --input wheel --app build/release/apps/wheelins_run
             --score-app build/release/apps/wheelins_score --dir JOBDIR
             [--truth FILE] [--scores scores.json] [--trajectory vehicle.txt]

A failing run (non-zero exit, missing outputs, a scoring failure) is not an
error of this script: status.json then says "failed", names the log and
quotes its last lines, so the other jobs and the report still finish and the
workflow's final check lists the failed jobs by name (docs/workflow.md).
Scores: the run's --scores file (default scores.json) when it wrote one
(configs with a truth file), else wheelins_score on the --trajectory file
(default vehicle.txt) against --truth.
Events: the run's events.csv (gaps, divergences, re-acquisitions, window
restarts, graph splits with their times; wheelins/core/run_events.h) go into
status.json as event_counts (by kind), events_total and the first
EVENTS_LISTED events (events_list). Exit status 3 of wheelins_run (the EKF
diverged and recovered; every output is written) is a finished run: scored,
status "ok", its divergences in the events.
Provenance (manifest.PROVENANCE_COLUMNS of status.json and results.csv): the
repository's commit ("-dirty" with changed tracked files), the SHA-256 of the
derived config.yaml, the core count of the machine that ran the job
(os.cpu_count(): a cluster node's) and the threads the job was granted
(--threads, Snakemake's {threads}; a smoother.threads above it is capped).
GNSS outages: when the run's output folder has gnss_outages.txt (the outages
a GNSS-aided run applied, wheelins/core/outage_schedule.h), the outages are
scored: from the run's scores file when it has an "outages" object, else
wheelins_score --outages on the --trajectory file against the truth, into
JOBDIR/outage_scores.json. Their summary goes into status.json as the
OUTAGE_COLUMNS (outage_<key> of the "outages" object, evaluation/score.h
OutageFigures) and the intervals as "outages" ([[start, end], ...] [s], for
the plots); without the file these are null and [] (no GNSS outages).
"""
import argparse
import hashlib
import json
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import derive_config  # noqa: E402
from manifest import OUTAGE_COLUMNS, OUTAGE_KEYS  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # the repository

SCORE_KEYS = {  # status.json key -> scores.json key (evaluation/score.h ToJson)
    "drift_mean_pct": "drift_mean_pct", "drift_std_pct": "drift_std_pct",
    "heading_rms_deg": "heading_rms_deg", "heading_max_deg": "heading_max_deg",
    "final_pct": "horizontal_final_pct", "horizontal_rms_m": "horizontal_rms_m",
    "horizontal_max_m": "horizontal_max_m", "distance_m": "distance_m",
}
OUTAGE_FILE = "gnss_outages.txt"  # written by a run with GNSS outages
OUTAGE_SCORES = "outage_scores.json"  # in the job folder
LOG_TAIL_LINES = 15
EXIT_DIVERGED = 3  # wheelins_run: the EKF diverged (recovered; the outputs are written)
EVENTS_FILE = "events.csv"
EVENTS_HEADER = "t_s,kind,detail"
EVENT_KINDS = ("gap", "divergence", "reacquisition", "restart", "split")
EVENTS_LISTED = 10


def tail(path, n=LOG_TAIL_LINES):
    try:
        with open(path, errors="replace") as f:
            return "".join(f.readlines()[-n:])
    except OSError:
        return ""


def imu_samples(summary_path):
    try:
        text = open(summary_path).read()
    except OSError:
        return None
    m = re.search(r"imu samples:\s*(\d+)", text)
    return int(m.group(1)) if m else None


def read_events(path):
    """The events of a run's events.csv: [{"t_s", "kind", "detail"}] in file order, or None
    when there is no such file (an older wheelins_run). ValueError naming the file and the
    line on a malformed one."""
    if not os.path.isfile(path):
        return None
    events = []
    with open(path) as f:
        lines = f.read().splitlines()
    if not lines or lines[0] != EVENTS_HEADER:
        raise ValueError("%s: line 1: not an events file (expected %r)" % (path, EVENTS_HEADER))
    for n, line in enumerate(lines[1:], start=2):
        if not line:
            continue
        fields = line.split(",", 2)
        if len(fields) != 3 or fields[1] not in EVENT_KINDS:
            raise ValueError("%s: line %d: expected t_s,kind,detail with kind one of %s, got %r"
                             % (path, n, ", ".join(EVENT_KINDS), line))
        try:
            t = float(fields[0])
        except ValueError:
            raise ValueError("%s: line %d: t_s %r is not a number" % (path, n, fields[0]))
        events.append({"t_s": t, "kind": fields[1], "detail": fields[2]})
    return events


def event_fields(events):
    """status.json fields of a run's events (None: unknown)."""
    if events is None:
        return {"event_counts": None, "events_total": None, "events_list": []}
    counts = {k: sum(1 for e in events if e["kind"] == k) for k in EVENT_KINDS}
    return {"event_counts": counts, "events_total": len(events), "events_list": events[:EVENTS_LISTED]}


def read_outage_intervals(path):
    """[[start, end], ...] of an outage file (WriteOutageFile's layout: '#' comments, "start end" a
    line). ValueError naming the file and the line on a malformed one (the scorer checks the rest)."""
    out = []
    with open(path) as f:
        for n, line in enumerate(f, start=1):
            if not line.strip() or line.startswith("#"):
                continue
            fields = line.split()
            try:
                start, end = (float(x) for x in fields)
            except ValueError:
                raise ValueError("%s: line %d: expected \"start end\" (two numbers), got %r"
                                 % (path, n, line.rstrip()))
            out.append([start, end])
    return out


def outage_fields(scores):
    """status.json fields of a scores file's "outages" object (None: not scored)."""
    o = (scores or {}).get("outages")
    return {c: (o.get(k) if o is not None else None) for k, c in zip(OUTAGE_KEYS, OUTAGE_COLUMNS)}


def project_commit(root):
    """The commit of the repository at `root` (git rev-parse HEAD), with "-dirty" when a tracked
    file differs from it; "unknown" outside a git checkout (a tarball) or without git."""
    try:
        head = subprocess.run(["git", "-C", root, "rev-parse", "HEAD"], stdout=subprocess.PIPE,
                              stderr=subprocess.DEVNULL, text=True)
        if head.returncode != 0:
            return "unknown"
        dirty = subprocess.run(["git", "-C", root, "status", "--porcelain", "--untracked-files=no"],
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    except OSError:
        return "unknown"
    return head.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def file_sha256(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def capped_threads(overrides, granted):
    """The overrides with a smoother.threads above the CPUs Snakemake granted (--cores, or the
    Slurm job's --cpus-per-task) lowered to them: the run uses what it was scheduled for."""
    section = overrides.get("smoother")
    if isinstance(section, dict) and isinstance(section.get("threads"), int) and section["threads"] > granted:
        overrides = dict(overrides, smoother=dict(section, threads=granted))
    return overrides


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--job", required=True)
    p.add_argument("--base-config", required=True)
    p.add_argument("--overrides", default="{}")
    p.add_argument("--estimator", required=True, help="wheelins_run --estimator")
    p.add_argument("--input", default="wheel", choices=["wheel", "body"])
    p.add_argument("--scores", default="scores.json", help="the run's scores file (in its output folder)")
    p.add_argument("--trajectory", default="vehicle.txt", help="the run's vehicle trajectory file")
    p.add_argument("--app", required=True)
    p.add_argument("--score-app", required=True)
    p.add_argument("--dir", required=True)
    p.add_argument("--truth", default="")
    p.add_argument("--threads", type=int, default=1,
                   help="CPUs granted to the job (Snakemake's {threads}); caps smoother.threads")
    a = p.parse_args(argv)

    os.makedirs(a.dir, exist_ok=True)
    out_dir = os.path.join(a.dir, "out")
    log = os.path.join(a.dir, "run.log")
    status = {"job": a.job, "status": "ok", "log": os.path.abspath(log), "estimator_run": a.estimator,
              "returncode": 0, "message": "", "output": os.path.abspath(out_dir), "truth": "",
              "scores_file": a.scores, "trajectory": a.trajectory}
    for k in list(SCORE_KEYS) + OUTAGE_COLUMNS + ["imu_samples", "wall_s", "samples_per_s"]:
        status[k] = None
    status["outages"] = []
    status["outages_file"] = ""
    status.update(event_fields(None))
    # Provenance: the project's commit (this script's repository), the hash of the derived
    # config the run read, the cores of the machine that ran it and the threads it was given.
    status.update({"commit": project_commit(ROOT), "config_sha256": None, "cores": os.cpu_count(),
                   "threads": a.threads})
    status["events_file"] = os.path.abspath(os.path.join(out_dir, EVENTS_FILE))

    def finish(state, message=""):
        status["status"] = state
        status["message"] = message or status["message"]
        with open(os.path.join(a.dir, "status.json"), "w") as f:
            json.dump(status, f, indent=1)
        return 0

    config = os.path.join(a.dir, "config.yaml")
    try:
        cfg = derive_config.write(a.base_config, capped_threads(json.loads(a.overrides), a.threads), config,
                                  "job " + a.job)
    except (OSError, ValueError) as e:
        open(log, "w").write("deriving the config failed: %s\n" % e)
        return finish("failed", str(e))
    status["config_sha256"] = file_sha256(config)

    cmd = [a.app, "--config", config, "--estimator", a.estimator, "--output", out_dir,
           "--minloglevel=1"]
    with open(log, "w") as lf:
        lf.write("$ %s\n" % " ".join(cmd))
        lf.flush()
        t0 = time.monotonic()
        try:
            rc = subprocess.call(cmd, stdout=lf, stderr=subprocess.STDOUT)
        except OSError as e:
            lf.write("cannot start %s: %s\n" % (a.app, e))
            rc = 127
        wall = time.monotonic() - t0
    status["returncode"] = rc
    status["wall_s"] = wall
    if rc not in (0, EXIT_DIVERGED):
        return finish("failed", "wheelins_run exited with %d:\n%s" % (rc, tail(log)))
    try:
        status.update(event_fields(read_events(status["events_file"])))
    except (OSError, ValueError) as e:
        return finish("failed", "reading the run's events failed: %s" % e)
    if rc == EXIT_DIVERGED:
        status["message"] = "wheelins_run exited with 3: the EKF diverged (recovered), see the events"

    n = imu_samples(os.path.join(out_dir, "summary.txt"))
    status["imu_samples"] = n
    status["samples_per_s"] = n / wall if n and wall > 0 else None

    truth = a.truth or ((cfg.get("truth") or {}).get("path", "") if isinstance(cfg.get("truth"), dict) else "")
    status["truth"] = truth
    scores_path = os.path.join(out_dir, a.scores)
    vehicle = os.path.join(out_dir, a.trajectory)
    def score(json_path, extra=()):
        cmd = [a.score_app, "--estimate", vehicle, "--truth", truth, "--estimate_frame", "vehicle",
               "--json", json_path, "--label", a.job, "--minloglevel=1"] + list(extra)
        with open(log, "a") as lf:
            lf.write("$ %s\n" % " ".join(cmd))
            lf.flush()
            return subprocess.call(cmd, stdout=lf, stderr=subprocess.STDOUT)

    if not os.path.isfile(scores_path) and truth:
        src = score(scores_path)
        if src != 0:
            return finish("failed", "wheelins_score exited with %d:\n%s" % (src, tail(log)))
    scores = {}
    if os.path.isfile(scores_path):
        with open(scores_path) as f:
            scores = json.load(f)
        for k, sk in SCORE_KEYS.items():
            status[k] = scores.get(sk)
    outage_file = os.path.join(out_dir, OUTAGE_FILE)
    if os.path.isfile(outage_file):
        status["outages_file"] = os.path.abspath(outage_file)
        try:
            status["outages"] = read_outage_intervals(outage_file)
        except (OSError, ValueError) as e:
            return finish("failed", "reading the run's outages failed: %s" % e)
        if "outages" not in scores and truth:
            outage_scores = os.path.join(a.dir, OUTAGE_SCORES)
            src = score(outage_scores, ["--outages", outage_file])
            if src != 0:
                return finish("failed", "wheelins_score --outages exited with %d:\n%s" % (src, tail(log)))
            with open(outage_scores) as f:
                scores = json.load(f)
        status.update(outage_fields(scores))
    return finish("ok")


if __name__ == "__main__":
    sys.exit(main())
