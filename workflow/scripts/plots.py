#!/usr/bin/python3
"""The report's PNG plots (matplotlib, Agg), from the jobs' series.npz and results.json.

  plots.py --manifest M.yaml --root REPO --out OUT

Per dataset (its first seed; every estimator/variant that ran): trajectories
over the truth (north-east), horizontal error against distance, heading
error against time, the estimated gyro bias and scale factor of each axis
with +-3 sigma (std.txt) against the true turn-on values (sensor_truth.yaml).
For a dataset with runs with GNSS outages (series.npz "outages"): the
unaligned horizontal error against time with the outages shaded, one panel
per outage schedule (e.g. per phase of config/outages.yaml), every run of
that schedule in it (<dataset>_outage_error.png; without such runs the
panel says so). Over all datasets: bars of the manifest's plots.bars metrics per estimator
(mean over seeds, whiskers min..max) and the run time (wall_s, samples/s).
A panel with nothing to show says so (e.g. every run of it failed).
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import collect  # noqa: E402
import manifest  # noqa: E402

DPI = 110
AXES = "xyz"


def systems(m):
    return [(e["name"], v) for e in m["estimators"].values() for v in e["variants"]]


def label(est, var):
    return est if var == "default" else "%s/%s" % (est, var)


COLORS = {}  # label -> colour, by the manifest's order (the same in every plot)


def color(name):
    return COLORS.get(name, "gray")


def load_series(m, out, dataset, seed, rows):
    """[(label, arrays)] of the ok runs of (dataset, seed), and the labels of the failed ones."""
    ok, failed = [], []
    for est, var in systems(m):
        row = next((r for r in rows if r["dataset"] == dataset and r["estimator"] == est
                    and r["variant"] == var and str(r["seed"] or manifest.NO_SEED) == seed), None)
        if row is None:
            continue
        path = os.path.join(manifest.job_dir(out, {"dataset": dataset, "estimator": est,
                                                   "variant": var, "seed": seed}), "series.npz")
        if row["status"] != "ok" or not os.path.isfile(path):
            failed.append(label(est, var))
            continue
        with np.load(path) as z:
            arrays = {k: z[k] for k in z.files}
        if "failed" in arrays:  # the run's outputs could not be read (series.py said why)
            failed.append(label(est, var) + " (outputs unreadable)")
        else:
            ok.append((label(est, var), arrays))
    return ok, failed


def note(ax, failed, empty_text=None):
    if failed:
        ax.text(0.01, 0.01, "failed: " + ", ".join(failed), transform=ax.transAxes, fontsize=8,
                color="firebrick", va="bottom")
    if empty_text:
        ax.text(0.5, 0.5, empty_text, transform=ax.transAxes, ha="center", va="center", color="gray")


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def plot_trajectory(path, title, series, failed):
    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    truth = next((a["truth_ne"] for _, a in series if "truth_ne" in a), None)
    if truth is not None:
        ax.plot(truth[:, 1], truth[:, 0], color="black", lw=2.2, alpha=0.45, label="truth")
    for name, a in series:
        ax.plot(a["est_ne"][:, 1], a["est_ne"][:, 0], lw=1.0, label=name, color=color(name))
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if series or truth is not None:
        ax.legend(fontsize=8)
    note(ax, failed, None if series else "no run to show")
    save(fig, path)


def plot_error(path, title, series, failed, xkey, ykey, xlabel, ylabel):
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    shown = 0
    for name, a in series:
        if ykey not in a:
            continue
        x = a[xkey] - (a[xkey][0] if xkey == "t" else 0.0)
        ax.plot(x, a[ykey], lw=1.0, label=name, color=color(name))
        shown += 1
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if shown:
        ax.legend(fontsize=8)
    note(ax, failed, None if shown else "no run with truth to show")
    save(fig, path)


def plot_outage_error(path, title, series, failed):
    """The unaligned horizontal error over time, outages shaded, a panel per outage schedule."""
    groups = {}  # outage intervals -> [(label, arrays)]
    for name, a in series:
        if "outages" in a and "horizontal_error_unaligned" in a:
            groups.setdefault(tuple(map(tuple, a["outages"].tolist())), []).append((name, a))
    fig, axes = plt.subplots(max(1, len(groups)), 1, figsize=(8.0, 2.6 * max(1, len(groups))), squeeze=False)
    for ax, (outages, runs) in zip(axes[:, 0], groups.items()):
        t0 = min(float(a["t"][0]) for _, a in runs)
        for k, (start, end) in enumerate(outages):
            ax.axvspan(start - t0, end - t0, color="gray", alpha=0.2, lw=0,
                       label="GNSS outage" if k == 0 else None)
        for name, a in runs:
            ax.plot(a["t"] - t0, a["horizontal_error_unaligned"], lw=1.0, label=name, color=color(name))
        ax.set_ylabel("horizontal error [m]")
        ax.set_title("%d outage(s), the first at %.0f s" % (len(outages), outages[0][0] - t0) if outages
                     else "no outage", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=4)
    axes[-1, 0].set_xlabel("time from start [s]")
    fig.suptitle(title + " (not aligned, as the outages are scored)", fontsize=10)
    note(axes[-1, 0], failed, None if groups else "no run with GNSS outages")
    save(fig, path)


def plot_imu_errors(path, title, series, failed):
    fig, axes = plt.subplots(2, 3, figsize=(11, 5.6), sharex=True)
    rows = (("bg", "bg_std", "bg_true", "gyro bias [deg/h]"), ("sg", "sg_std", "sg_true", "gyro scale [ppm]"))
    shown = 0
    for i, (key, std_key, true_key, what) in enumerate(rows):
        for j in range(3):
            ax = axes[i, j]
            drawn = set()
            for name, a in series:
                c = color(name)
                true = a[true_key][j] if true_key in a else np.nan
                imu = str(a["imu"]) if "imu" in a else "wheel"
                if np.isfinite(true) and imu not in drawn:  # once per IMU (wheel or body)
                    drawn.add(imu)
                    ax.axhline(true, color="black" if imu == "wheel" else "dimgray",
                               ls="--" if imu == "wheel" else ":", lw=1.2,
                               label="truth (turn-on), %s IMU" % imu)
                if key not in a:
                    continue
                sd = np.interp(a["ie_t"], a["std_t"], a[std_key][:, j])
                if not np.any(sd > 0):
                    continue  # not a state of this run (e.g. the 9-state EKF)
                t = a["ie_t"] - a["ie_t"][0]
                ax.plot(t, a[key][:, j], color=c, lw=1.0, label=name)
                ax.fill_between(t, a[key][:, j] - 3 * sd, a[key][:, j] + 3 * sd, color=c, alpha=0.15,
                                lw=0)
                shown += 1
            ax.set_title("%s %s" % (what.split(" [")[0], AXES[j]), fontsize=9)
            if j == 0:
                ax.set_ylabel(what)
            if i == 1:
                ax.set_xlabel("time [s]")
            ax.grid(alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, fontsize=8, loc="lower center", ncol=min(6, len(handles)))
    fig.suptitle(title + " (band: +-3 sigma of std.txt)", fontsize=10)
    note(axes[1, 0], failed, None if shown else "no IMU-error estimate to show")
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def _stats(rows, dataset, est, var, metric):
    vals = [r[metric] for r in rows if r["dataset"] == dataset and r["estimator"] == est
            and r["variant"] == var and r["status"] == "ok" and r.get(metric) is not None
            and math.isfinite(r[metric])]
    if not vals:
        return None
    return float(np.mean(vals)), float(np.min(vals)), float(np.max(vals))


def plot_bars(path, m, rows, metrics, title, log=False):
    datasets = list(m["datasets"])
    syss = systems(m)
    fig, axes = plt.subplots(1, len(metrics), figsize=(max(8.0, 4.2 * len(metrics)), 3.8), squeeze=False)
    width = 0.8 / max(1, len(syss))
    for ax, metric in zip(axes[0], metrics):
        any_bar = False
        for k, (est, var) in enumerate(syss):
            xs, ys, lo, hi = [], [], [], []
            for d, ds in enumerate(datasets):
                s = _stats(rows, ds, est, var, metric)
                x = d - 0.4 + width * (k + 0.5)
                if s is None:
                    ax.text(x, 0.01, "n/a", rotation=90, fontsize=7, ha="center", va="bottom", color="gray",
                            transform=ax.get_xaxis_transform())
                    continue
                xs.append(x)
                ys.append(s[0])
                lo.append(s[0] - s[1])
                hi.append(s[2] - s[0])
            if xs:
                ax.bar(xs, ys, width, yerr=[lo, hi], capsize=2, label=label(est, var), color=color(label(est, var)))
                any_bar = True
        ax.set_xticks(range(len(datasets)))
        ax.set_xticklabels(datasets, fontsize=8)
        ax.set_title("%s [%s]%s" % (metric, collect.UNITS.get(metric, ""), ", log scale" if log else ""),
                     fontsize=9)
        if log and any_bar:
            ax.set_yscale("log")
        ax.grid(axis="y", alpha=0.3)
        if any_bar:
            ax.legend(fontsize=7)
        else:
            ax.text(0.5, 0.5, "n/a for every run", transform=ax.transAxes, ha="center", va="center",
                    color="gray")
    fig.suptitle(title, fontsize=10)
    save(fig, path)


def main():
    a, m = manifest.step_args(__doc__)
    COLORS.update({label(e, v): "C%d" % (i % 10) for i, (e, v) in enumerate(systems(m))})
    with open(os.path.join(a.out, "results.json")) as f:
        rows = json.load(f)
    plots = os.path.join(a.out, "plots")
    os.makedirs(plots, exist_ok=True)
    for ds in m["datasets"].values():
        seed = ds["seeds"][0]
        series, failed = load_series(m, a.out, ds["name"], seed, rows)
        tag = ds["name"] + ("" if seed == manifest.NO_SEED else " (seed %s)" % seed)
        base = os.path.join(plots, ds["name"])
        plot_trajectory(base + "_trajectory.png", "%s: trajectories" % tag, series, failed)
        plot_error(base + "_horizontal_error.png", "%s: horizontal error" % tag, series, failed,
                   "distance", "horizontal_error", "distance travelled [m]", "horizontal error [m]")
        plot_error(base + "_heading_error.png", "%s: vehicle heading error" % tag, series, failed,
                   "t", "heading_error", "time from start [s]", "heading error [deg]")
        plot_imu_errors(base + "_imu_errors.png", "%s: estimated gyro errors" % tag, series, failed)
        plot_outage_error(base + "_outage_error.png", "%s: horizontal error in GNSS outages" % tag, series,
                          failed)
    plot_bars(os.path.join(plots, "metrics.png"), m, rows, m["plots"]["bars"],
              "errors per estimator (mean over seeds, whiskers min..max)")
    plot_bars(os.path.join(plots, "runtime.png"), m, rows, ["wall_s", "samples_per_s"],
              "run time per job (wall clock of wheelins_run, its I/O included)", log=True)


if __name__ == "__main__":
    main()
