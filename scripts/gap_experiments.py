#!/usr/bin/python3
"""Gaps while driving (issue 12, item 1): the extra error of a gap in the data.

    /usr/bin/python3 scripts/gap_experiments.py [--build build/release]
        [--out /tmp/wheelins_gap_experiments] [--wid ../shared/data/wid]
        [--gaps 0.5,1.5,3] [--no-old] [--estimator ekf|batch|smoother]
        [--datasets robot-track1,car-track3,wid] [--set SECTION.KEY=VALUE ...]

For each dataset it runs the EKF (wheelins_run, the dataset's own config)
once on the whole record and once per gap with the samples of
(t_g, t_g + gap] removed from the IMU file, t_g the first time after 40 % of
the record from which the wheel speed stays above 2 m/s (1 m/s on the robot)
for gap + 1 s; the first sample after the cut then has dt = the gap, which
the IMU reader reports as a gap (imu.max_gap). Reported per run: the
distance the wheel centre drove in the gap (from the gyro), the extra final
error (horizontal distance between the final positions of the gapped run
and of the whole run) in m and in % of the gap distance, the final error
against the reference (scores.json: truth of the simulation; WID: the GNSS
antenna, protocol alignment) and whether the run reported a divergence. With
--no-old omitted it also runs each gap with the previous behaviour
(ekf.gap_reacquisition: false, ekf.divergence.enabled: false: predict
through the gap with P inflated) for comparison.

--estimator runs the batch or the sliding-window smoother instead of the EKF
(wheelins_run --estimator; docs/smoother.md "Gaps"); --datasets picks the
routes and whether the WID hubs run.

Datasets: data/generated/robot-track1 and car-track3 (Wheel-IMU configs;
scripts/generate_datasets.sh), and the WID rear hubs IMU2 / IMU4 of trials
02, 04, 08 imported with wheelins_import_wid into OUT (skipped with a message
when the WID folder is absent). Nothing is written into the source tree.
Results: printed and written to OUT/results.md.
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROUTES = ["robot-track1", "car-track3"]
WID_TRIALS = ["trial02", "trial04", "trial08"]
WID_HUBS = ["IMU2", "IMU4"]
SEARCH_FROM = 0.4    # fraction of the record
FIELDS = 7           # Wheel-INS binary: t, gyro xyz, accel xyz (float64)


def run(cmd, log, ok=(0,)):
    with open(log, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    if r.returncode not in ok:
        sys.exit("failed (%d): %s\n  see %s" % (r.returncode, " ".join(cmd), log))
    return r.returncode


def absolute(cfg, base):
    for section, key in (("imu", "path"), ("truth", "path"), ("odometer", "path")):
        if section in cfg and key in cfg[section]:
            p = cfg[section][key]
            if not os.path.isabs(p):
                cfg[section][key] = os.path.normpath(os.path.join(base, p))
    return cfg


def axle_speed(cfg, imu):
    """Wheel speed |omega . axle| r (the mounting angles are small)."""
    inst = cfg.get("installation", {})
    r = float(inst.get("wheel_radius", 0.3))
    axis = inst.get("axle_axis", "+x")
    i = "xyz".index(axis[-1]) if isinstance(axis, str) else 0
    return np.abs(imu[:, 1 + i]) * r


def gap_start(t, speed, min_speed, need):
    i0 = int(np.searchsorted(t, t[0] + SEARCH_FROM * (t[-1] - t[0])))
    start = None
    for i in range(i0, len(t)):
        if speed[i] < min_speed:
            start = None
            continue
        if start is None:
            start = t[i]
        if t[i] - start >= need:
            return start
    return None


def final_position(out_dir):
    traj = np.loadtxt(os.path.join(out_dir, "vehicle.txt"), comments="#", ndmin=2)
    return traj[-1, 0], traj[-1, 1:3]


ESTIMATOR = "ekf"
OVERRIDES = []  # (section, key, value) from --set


def parse_set(text):
    """--set section.key=value (value parsed as YAML)."""
    path, value = text.split("=", 1)
    section, key = path.split(".", 1)
    return section, key, yaml.safe_load(value)


def one_run(apps, cfg, imu_path, out_dir, ekf_extra=None):
    os.makedirs(out_dir, exist_ok=True)
    c = json.loads(json.dumps(cfg))
    c["imu"]["path"] = imu_path
    if ekf_extra:
        c.setdefault("ekf", {}).update(ekf_extra)
    for section, key, value in OVERRIDES:
        c.setdefault(section, {})[key] = value
    path = os.path.join(out_dir, "config.yaml")
    with open(path, "w") as f:
        yaml.safe_dump(c, f, sort_keys=False)
    # 3: the divergence monitor fired; 1 (previous behaviour only): stopped
    # by the impossible-state check of the outputs (outputs.h).
    rc = run([os.path.join(apps, "wheelins_run"), "--config", path, "--estimator", ESTIMATOR,
              "--output", out_dir], os.path.join(out_dir, "run.log"), ok=(0, 1, 3))
    res = {"diverged": rc == 3, "stopped": rc == 1}
    scores = os.path.join(out_dir, "scores.json")
    if os.path.exists(scores):
        with open(scores) as f:
            s = json.load(f)
        res["final_pct"] = s.get("horizontal_final_pct")
    if not res["stopped"]:
        res["t_end"], res["p_end"] = final_position(out_dir)
    return res


def dataset(apps, name, cfg_path, out, gaps, min_speed, old):
    base = os.path.dirname(os.path.abspath(cfg_path))
    with open(cfg_path) as f:
        cfg = absolute(yaml.safe_load(f), base)
    imu = np.fromfile(cfg["imu"]["path"], dtype="<f8").reshape(-1, FIELDS)
    t = imu[:, 0]
    speed = axle_speed(cfg, imu)
    ref = one_run(apps, cfg, cfg["imu"]["path"], os.path.join(out, name, "whole"))
    rows = []
    for gap in gaps:
        tg = gap_start(t, speed, min_speed, gap + 1.0)
        if tg is None:
            print("%s: no drive of %.1f s to cut" % (name, gap + 1.0))
            continue
        cut = (t > tg) & (t <= tg + gap)
        dt = np.diff(t, prepend=t[0])
        driven = float(np.sum(speed[cut] * dt[cut]))
        gdir = os.path.join(out, name, "gap%g" % gap)
        os.makedirs(gdir, exist_ok=True)
        cut_path = os.path.join(gdir, "imu_cut.bin")
        imu[~cut].astype("<f8").tofile(cut_path)
        row = {"dataset": name, "gap": gap, "t_gap": tg - t[0], "driven": driven,
               "speed": driven / gap, "ref_final_pct": ref.get("final_pct")}
        variants = [("new", None)]
        if old:
            variants.append(("old", {"gap_reacquisition": False, "divergence": {"enabled": False}}))
        for label, extra in variants:
            r = one_run(apps, cfg, cut_path, os.path.join(gdir, label), extra)
            row[label + "_extra"] = (None if r["stopped"] else
                                     float(np.hypot(*(r["p_end"] - ref["p_end"]))))
            row[label + "_final_pct"] = None if r["stopped"] else r.get("final_pct")
            row[label + "_stopped"] = r["stopped"]
            row[label + "_diverged"] = r["diverged"]
        rows.append(row)
        print(fmt_row(row, old), flush=True)
    return rows


def fmt(x, f="%.2f"):
    return "-" if x is None else f % x


def fmt_row(r, old):
    s = "| %s | %.1f | +%.0f | %.1f | %.2f | %s | %s | %s (%s) | %s |" % (
        r["dataset"], r["gap"], r["t_gap"], r["speed"], r["driven"], fmt(r["ref_final_pct"]),
        fmt(r["new_final_pct"]), fmt(r["new_extra"]), fmt(100.0 * r["new_extra"] / r["driven"], "%.1f %%"),
        "yes" if r["new_diverged"] else "no")
    if old:
        s += " %s | %s |" % ("stopped (impossible speed)" if r["old_stopped"] else fmt(r["old_extra"]),
                             fmt(r["old_final_pct"]))
    return s


def header(old):
    h = ("| dataset | gap [s] | at [s] | speed [m/s] | driven in gap [m] | final error whole run [%] "
         "| final error with gap [%] | extra final error [m] (% of gap distance) | divergence reported |")
    s = "|---|---|---|---|---|---|---|---|---|"
    if old:
        h += " previous behaviour: extra [m] | previous: final [%] |"
        s += "---|---|"
    return h + "\n" + s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--out", default="/tmp/wheelins_gap_experiments")
    ap.add_argument("--wid", default=os.path.join(ROOT, "..", "shared", "data", "wid"))
    ap.add_argument("--gaps", default="0.5,1.5,3")
    ap.add_argument("--no-old", action="store_true")
    ap.add_argument("--estimator", default="ekf", choices=["ekf", "batch", "smoother"])
    ap.add_argument("--datasets", default=",".join(ROUTES + ["wid"]))
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="config override for every run, e.g. smoother.max_bridged_gap=0")
    args = ap.parse_args()
    global ESTIMATOR
    ESTIMATOR = args.estimator
    OVERRIDES.extend(parse_set(t) for t in args.set)
    wanted = args.datasets.split(",")
    apps = os.path.join(args.build, "apps")
    gaps = [float(g) for g in args.gaps.split(",")]
    old = not args.no_old
    os.makedirs(args.out, exist_ok=True)
    print(header(old))
    rows = []
    for route in [r for r in ROUTES if r in wanted]:
        cfg = os.path.join(ROOT, "data", "generated", route, "wheel_imu.yaml")
        if not os.path.exists(cfg):
            print("%s: not generated (scripts/generate_datasets.sh %s): skipped" % (route, route))
            continue
        min_speed = 1.0 if route.startswith("robot") else 2.0
        rows += dataset(apps, route, cfg, args.out, gaps, min_speed, old)
    if "wid" not in wanted:
        pass
    elif os.path.isdir(os.path.join(args.wid, WID_TRIALS[0])):
        for trial in WID_TRIALS:
            for hub in WID_HUBS:
                name = "%s_%s" % (trial, hub)
                ds = os.path.join(args.out, "wid", name)
                os.makedirs(ds, exist_ok=True)
                run([os.path.join(apps, "wheelins_import_wid"), "--trial", os.path.join(args.wid, trial),
                     "--imu", hub, "--output", ds, "--gnss_section=false"],  # dead reckoning
                    os.path.join(ds, "import.log"))
                rows += dataset(apps, name, os.path.join(ds, "config.yaml"), args.out, gaps, 2.0, old)
    else:
        print("WID recordings not found at %s: WID rows SKIPPED" % args.wid)
    with open(os.path.join(args.out, "results.md"), "w") as f:
        f.write(header(old) + "\n" + "\n".join(fmt_row(r, old) for r in rows) + "\n")
    print("written: %s" % os.path.join(args.out, "results.md"))


if __name__ == "__main__":
    main()
