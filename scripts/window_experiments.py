#!/usr/bin/python3
"""Sliding-window smoother against the EKF (docs/smoother.md, "Sliding-window
smoother", Accuracy): runs wheelins_run --estimator ekf and --estimator
smoother on generated datasets (one folder per seed, wheelins_simulate
--seed N) and prints the paper's drift MEAN and the heading RMS of each
(scores.json of vehicle.txt: the causal estimate; scores_smoothed.json), the
mean and spread over the seeds, and the drift against the window length
(--sweep: more window lengths, on every seed).

  /usr/bin/python3 scripts/window_experiments.py --build build/window \
      --data /tmp/window/data --out /tmp/window/runs \
      --datasets robot-track1 car-track3 --seeds 2 3 4 5 6 --windows 5 \
      --sweep 2 5 10 30

A window config is the dataset's wheel_imu.yaml with a `smoother:` section
appended, written next to it (relative paths resolve from there).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys


REPORT_ONLY = False


def run(build, config, estimator, out):
    if REPORT_ONLY or os.path.exists(os.path.join(out, "summary.txt")):
        return
    os.makedirs(out, exist_ok=True)
    cmd = [os.path.join(build, "apps", "wheelins_run"), "--config", config, "--estimator",
           estimator, "--output", out, "--progress", "off"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.stderr.write(" ".join(cmd) + "\n" + r.stderr[-2000:] + "\n")


def window_config(data_dir, window, fej):
    base = os.path.join(data_dir, "wheel_imu.yaml")
    name = "window_%g%s.yaml" % (window, "_fej" if fej else "")
    path = os.path.join(data_dir, name)
    with open(base) as f:
        text = f.read()
    text += "\nsmoother:\n  window: %g\n  window_covariance: false\n" % window
    if fej:
        text += "  first_estimates: true\n"
    with open(path, "w") as f:
        f.write(text)
    return path


def metrics(path):
    try:
        with open(path) as f:
            j = json.load(f)
    except (OSError, ValueError):
        return None
    return j


def drift_and_heading(j):
    """(drift MEAN %, vehicle heading RMS deg) of a scores.json, NaN if absent."""
    if j is None:
        return (float("nan"), float("nan"))
    return (j.get("drift_mean_pct", float("nan")), j.get("heading_rms_deg", float("nan")))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build/window")
    ap.add_argument("--data", default="/tmp/window/data")
    ap.add_argument("--out", default="/tmp/window/runs")
    ap.add_argument("--datasets", nargs="+", default=["robot-track1", "car-track3"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[2, 3, 4, 5, 6])
    ap.add_argument("--windows", nargs="+", type=float, default=[5.0])
    ap.add_argument("--sweep", nargs="*", type=float, default=[])
    ap.add_argument("--fej", action="store_true", help="also run first_estimates: true")
    ap.add_argument("--report_only", action="store_true",
                    help="run nothing; report the runs already in --out")
    a = ap.parse_args()
    global REPORT_ONLY
    REPORT_ONLY = a.report_only
    rows = []
    for ds in a.datasets:
        for seed in a.seeds:
            d = os.path.join(a.data, "%s-s%d" % (ds, seed))
            if not os.path.exists(os.path.join(d, "wheel_imu.yaml")):
                sys.stderr.write("missing %s\n" % d)
                continue
            o = os.path.join(a.out, "%s-s%d" % (ds, seed))
            run(a.build, os.path.join(d, "wheel_imu.yaml"), "ekf", os.path.join(o, "ekf"))
            ekf = drift_and_heading(metrics(os.path.join(o, "ekf", "scores.json")))
            windows = list(a.windows) + list(a.sweep)
            for w in sorted(set(windows)):
                for fej in ([False, True] if a.fej else [False]):
                    tag = "smoother_%g%s" % (w, "_fej" if fej else "")
                    run(a.build, window_config(d, w, fej), "smoother", os.path.join(o, tag))
                    c = drift_and_heading(metrics(os.path.join(o, tag, "scores.json")))
                    s = drift_and_heading(metrics(os.path.join(o, tag, "scores_smoothed.json")))
                    rows.append((ds, seed, w, fej, ekf, c, s))
    print("| dataset | seed | window [s] | FEJ | EKF drift % / heading deg | window causal | window smoothed |")
    print("|---|---|---|---|---|---|---|")
    for ds, seed, w, fej, e, c, s in rows:
        print("| %s | %d | %g | %s | %.3f / %.2f | %.3f / %.2f | %.3f / %.2f |" %
              (ds, seed, w, "yes" if fej else "no", e[0], e[1], c[0], c[1], s[0], s[1]))
    print()
    print("| dataset | window [s] | seeds | EKF drift mean (sd) | causal mean (sd) | smoothed mean (sd) | causal / EKF |")
    print("|---|---|---|---|---|---|---|")
    for ds in a.datasets:
        for w in sorted(set(a.windows) | set(a.sweep)):
            sel = [r for r in rows if r[0] == ds and r[2] == w and not r[3]]
            sel = [r for r in sel if r[5][0] == r[5][0]]  # runs that finished
            if len(sel) < 2:
                continue
            e = [r[4][0] for r in sel]
            c = [r[5][0] for r in sel]
            s = [r[6][0] for r in sel]
            print("| %s | %g | %d | %.3f (%.3f) | %.3f (%.3f) | %.3f (%.3f) | %.2f |" %
                  (ds, w, len(sel), statistics.mean(e), statistics.stdev(e), statistics.mean(c),
                   statistics.stdev(c), statistics.mean(s), statistics.stdev(s),
                   statistics.mean(c) / statistics.mean(e)))


if __name__ == "__main__":
    main()
