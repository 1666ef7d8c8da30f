#!/usr/bin/python3
"""Gaps and faults of a several-IMU run (issue 20 item 6; docs/vehicle.md
"Gaps and faults").

    /usr/bin/python3 scripts/vehicle_gap_experiments.py --dataset D [--dataset D2 ...]
        [--build build] [--out /tmp/vehicle_gaps] [--gaps 0.5,1.5,3]
        [--chain rear_left] [--estimators batch,ekf] [--no-single] [--min_speed V]

D is a simulated vehicle dataset (wheelins_simulate of a definition with
`wheel_imus:`, e.g. data/car2w-track3/simulation.yaml: D/vehicle.yaml,
D/<wheel>/wheel_imu.yaml). For each gap length the samples of
(t_g, t_g + gap] are removed from the chain's IMU file, t_g as in
scripts/gap_experiments.py (the first time after 40 % of the record from
which the chain's wheel speed stays above 2 m/s, 1 m/s when the dataset
name starts with "robot", for gap + 3 s). Each estimator runs the fused
vehicle config with the cut file and without a cut, and (unless
--no-single) the chain alone with and without the cut. Reported for the
gapped chain (its vehicle.txt, the wheel centre, against its truth.txt):

  jump      the largest step error of its output over the consecutive
            epochs from 1 s before the gap to 3 s after it:
            max |(p_k+1 - p_k) - (P_k+1 - P_k)| (horizontal, P the truth);
  err_end   the horizontal error at the first output epoch >= t_g + gap +
            1 s, minus the horizontal error of the run without the gap at
            the same epoch (what the gap added);
  drift     its drift rate MEAN (scores.json drift_mean_pct) over that of
            the run without the gap, and the heading RMS alike.

Results: printed and written to OUT/results.md. Nothing is written into the
source tree.
"""
import argparse
import json
import os
import sys

import numpy as np
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gap_experiments import FIELDS, absolute, axle_speed, gap_start, run  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
JUMP_BEFORE = 1.0   # [s] before the gap
JUMP_AFTER = 3.0    # [s] after it
ERR_AFTER = 1.0     # [s] after the gap's end


def load_yaml(path):
    with open(path) as f:
        return yaml.safe_load(f)


def dump_yaml(obj, path):
    with open(path, "w") as f:
        yaml.safe_dump(obj, f, sort_keys=False)


def chain_config(vehicle_path, chain):
    v = load_yaml(vehicle_path)
    for imu in v["imus"]:
        if imu["name"] == chain:
            return os.path.normpath(os.path.join(os.path.dirname(vehicle_path), imu["config"]))
    sys.exit("%s: no IMU named %s" % (vehicle_path, chain))


def write_configs(vehicle_path, chain, imu_path, out_dir):
    """The vehicle config and the chain's config with imu.path = imu_path, all paths absolute."""
    os.makedirs(out_dir, exist_ok=True)
    base = os.path.dirname(os.path.abspath(vehicle_path))
    v = load_yaml(vehicle_path)
    single = None
    for imu in v["imus"]:
        cfg_path = os.path.normpath(os.path.join(base, imu["config"]))
        if imu["name"] == chain:
            c = absolute(load_yaml(cfg_path), os.path.dirname(cfg_path))
            c["imu"]["path"] = imu_path
            single = os.path.join(out_dir, chain + ".yaml")
            dump_yaml(c, single)
            cfg_path = single
        imu["config"] = cfg_path
    if "truth" in v and not os.path.isabs(v["truth"]["path"]):
        v["truth"]["path"] = os.path.normpath(os.path.join(base, v["truth"]["path"]))
    vehicle = os.path.join(out_dir, "vehicle.yaml")
    dump_yaml(v, vehicle)
    return vehicle, single


def wheelins_run(apps, config, estimator, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    run([os.path.join(apps, "wheelins_run"), "--config", config, "--estimator", estimator,
         "--output", out_dir, "--progress", "off"], os.path.join(out_dir, "run.log"), ok=(0, 3))


KEEP = {"summary.txt", "scores.json", "run.log", "timing.txt"}


def prune(run_dir, chain, keep_track):
    """Removes a run's output files but its summaries, scores and log (and,
    keep_track, the chain's vehicle.txt): a car run writes about 1 GB."""
    for d, _, files in os.walk(run_dir):
        for f in files:
            rel = os.path.relpath(os.path.join(d, f), run_dir)
            if f in KEEP or (keep_track and rel == os.path.join(chain, "vehicle.txt")):
                continue
            os.remove(os.path.join(d, f))


def trajectory(path):
    return np.loadtxt(path, comments="#", ndmin=2)


def scores(path):
    with open(path) as f:
        s = json.load(f)
    return s


def horizontal_errors(est, truth):
    """Horizontal error of each estimate epoch against the truth interpolated."""
    tx = np.interp(est[:, 0], truth[:, 0], truth[:, 1])
    ty = np.interp(est[:, 0], truth[:, 0], truth[:, 2])
    return np.hypot(est[:, 1] - tx, est[:, 2] - ty), np.stack([tx, ty], axis=1)


def ratio(s, ref, key):
    """s[key] / ref[key]; None when either is not scored (a route shorter than the increment)."""
    a, b = s.get(key), ref.get(key)
    return None if a is None or b is None or b == 0 else a / b


def metrics(run_dir, ref_dir, chain, truth, tg, gap):
    est = trajectory(os.path.join(run_dir, chain, "vehicle.txt"))
    ref = trajectory(os.path.join(ref_dir, chain, "vehicle.txt"))
    err, tp = horizontal_errors(est, truth)
    w = (est[:, 0] >= tg - JUMP_BEFORE) & (est[:, 0] <= tg + gap + JUMP_AFTER)
    idx = np.nonzero(w)[0]
    jump = 0.0
    if len(idx) >= 2:
        d_est = np.diff(est[idx, 1:3], axis=0)
        d_true = np.diff(tp[idx], axis=0)
        jump = float(np.max(np.hypot(*(d_est - d_true).T)))
    k = int(np.searchsorted(est[:, 0], tg + gap + ERR_AFTER))
    ref_err, _ = horizontal_errors(ref, truth)
    kr = int(np.searchsorted(ref[:, 0], est[k, 0] - 1e-6))
    s = scores(os.path.join(run_dir, chain, "scores.json"))
    sr = scores(os.path.join(ref_dir, chain, "scores.json"))
    return {"jump": jump, "err_end": float(err[k] - ref_err[kr]),
            "drift": ratio(s, sr, "drift_mean_pct"), "heading": ratio(s, sr, "heading_rms_deg"),
            "t_end": float(est[-1, 0])}


def dataset(apps, d, args):
    name = os.path.basename(os.path.normpath(d))
    vehicle_path = os.path.join(d, "vehicle.yaml")
    cfg_path = chain_config(vehicle_path, args.chain)
    cfg = absolute(load_yaml(cfg_path), os.path.dirname(cfg_path))
    truth = trajectory(cfg["truth"]["path"])
    imu = np.fromfile(cfg["imu"]["path"], dtype="<f8").reshape(-1, FIELDS)
    t = imu[:, 0]
    speed = axle_speed(cfg, imu)
    min_speed = args.min_speed or (1.0 if name.startswith("robot") else 2.0)
    out = os.path.join(args.out, name)
    refs = {}
    for est in args.estimators:
        vehicle, single = write_configs(vehicle_path, args.chain, cfg["imu"]["path"],
                                        os.path.join(out, "whole"))
        wheelins_run(apps, vehicle, est, os.path.join(out, "whole", "fused_" + est))
        refs[("fused", est)] = os.path.join(out, "whole", "fused_" + est)
        prune(refs[("fused", est)], args.chain, True)
        if args.single:
            o = os.path.join(out, "whole", "single_" + est)
            wheelins_run(apps, single, est, os.path.join(o, args.chain))
            refs[("single", est)] = o
            prune(o, args.chain, True)
    rows = []
    for gap in args.gaps:
        tg = gap_start(t, speed, min_speed, gap + JUMP_AFTER)
        if tg is None:
            print("%s: no drive of %.1f s to cut" % (name, gap + JUMP_AFTER))
            continue
        cut = (t > tg) & (t <= tg + gap)
        gdir = os.path.join(out, "gap%g" % gap)
        os.makedirs(gdir, exist_ok=True)
        cut_path = os.path.join(gdir, "imu_cut.bin")
        imu[~cut].astype("<f8").tofile(cut_path)
        vehicle, single = write_configs(vehicle_path, args.chain, cut_path, gdir)
        dt = np.diff(t, prepend=t[0])
        driven = float(np.sum(speed[cut] * dt[cut]))
        for est in args.estimators:
            kinds = [("fused", vehicle)] + ([("single", single)] if args.single else [])
            for kind, config in kinds:
                o = os.path.join(gdir, kind + "_" + est)
                wheelins_run(apps, config, est, o if kind == "fused" else os.path.join(o, args.chain))
                m = metrics(o, refs[(kind, est)], args.chain, truth, tg, gap)
                prune(o, args.chain, False)
                m.update({"dataset": name, "gap": gap, "at": tg - t[0], "driven": driven,
                          "estimator": est, "kind": kind})
                rows.append(m)
                print(fmt_row(m), flush=True)
        os.remove(cut_path)
    return rows


HEADER = ("| dataset | gap [s] | at [s] | driven [m] | estimator | run | jump [m] "
          "| error at gap end + 1 s, minus no gap [m] | drift / no gap | heading RMS / no gap |\n"
          "|---|---|---|---|---|---|---|---|---|---|")


def fmt_row(r):
    def f(x):
        return "-" if x is None else "%.2f" % x
    return "| %s | %.1f | %.0f | %.1f | %s | %s | %.3f | %.3f | %s | %s |" % (
        r["dataset"], r["gap"], r["at"], r["driven"], r["estimator"], r["kind"], r["jump"],
        r["err_end"], f(r["drift"]), f(r["heading"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dataset", action="append", required=True)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default="/tmp/vehicle_gaps")
    ap.add_argument("--gaps", default="0.5,1.5,3")
    ap.add_argument("--chain", default="rear_left")
    ap.add_argument("--estimators", default="batch,ekf")
    ap.add_argument("--min_speed", type=float, default=None,
                    help="[m/s] driving above this for the gap (default 2, robot* 1)")
    ap.add_argument("--no-single", dest="single", action="store_false")
    args = ap.parse_args()
    args.gaps = [float(g) for g in args.gaps.split(",")]
    args.estimators = args.estimators.split(",")
    apps = os.path.join(args.build, "apps")
    print(HEADER)
    rows = []
    for d in args.dataset:
        rows += dataset(apps, d, args)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "results.md"), "w") as f:
        f.write(HEADER + "\n" + "\n".join(fmt_row(r) for r in rows) + "\n")
    print("written: %s" % os.path.join(args.out, "results.md"))


if __name__ == "__main__":
    main()
