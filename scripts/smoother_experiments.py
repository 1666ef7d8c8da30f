#!/usr/bin/python3
"""The full-batch smoother against the EKF on the same data (docs/smoother.md,
"Full-batch smoother"), one command:

    /usr/bin/python3 scripts/smoother_experiments.py [--build build/release]
        [--out /tmp/wheelins_smoother_experiments] [--seeds 5] [--first_seed 1]
        [--prune] [--only sim,wid] [--wid ../shared/data/wid]

sim  robot-track1 and car-track3 with MEMS errors, seeds K0..K0+N-1
     (--first_seed K0, --seeds N): each seed is
     simulated (wheelins_simulate --config data/<name>/simulation.yaml
     --seed K) into OUT/sim/<name>_seed<K>; the paper protocol as
     scripts/ekf_experiments.py (mechanization.earth_rotation: true, the
     Earth rotation the simulated gyros sense); both estimators run on the
     same config (wheelins_run --estimator ekf | batch); the figures are
     the paper's drift rate (l = 100 m, drift MEAN) and the vehicle heading
     RMS from DIR/scores.json (evaluation/score.h). --prune keeps of each
     seed only what it scored and what scripts/smoother_bound.py reads
     (truth.txt, sensor_truth.yaml, paper.yaml, per estimator scores.json,
     summary.txt and std.txt, vehicle.txt thinned to one row per
     PRUNE_STEP_S, the last row kept): a car seed is otherwise about 1 GB.
wid  the WID rear hubs (IMU2, IMU4 of trials 02, 04, 08) imported with
     wheelins_import_wid, both estimators, scored with wheelins_score
     --align yaw (the yaw-only fit of scripts/wid_results.py, docs/wid.md;
     --wid_estimators chooses the estimators, default ekf,batch):
     drift MEAN (l = 100 m) and the final horizontal error as % of the
     distance.
The table is printed and written to OUT/results.md.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATASETS = ["robot-track1", "car-track3"]
WID_TRIALS = ["trial02", "trial04", "trial08"]
WID_REAR_HUBS = ["IMU2", "IMU4"]
ESTIMATORS = ["ekf", "batch"]
PRUNE_STEP_S = 0.1  # [s] rows kept by --prune (node epochs at updates.interval are on this grid)
PRUNE_DELETE = ["wheel_imu.bin", "body_imu.bin", "odometer.bin", "body_truth.txt"]
PRUNE_DELETE_OUT = ["traj.txt", "traj_tum.txt", "vehicle_tum.txt", "imuerror.txt"]
PRUNE_THIN_OUT = ["std.txt", "vehicle.txt"]


def run(cmd, log):
    with open(log, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    if r.returncode != 0:
        sys.exit("failed (%d): %s\n  see %s" % (r.returncode, " ".join(cmd), log))


def variant(src_yaml, dst_yaml, replace):
    """Copies a config with absolute paths and replaced keys."""
    base = os.path.dirname(os.path.abspath(src_yaml))
    out = []
    for line in open(src_yaml):
        m = re.match(r"^(\s*path:\s*)(\S+)(.*)$", line)
        if m and not os.path.isabs(m.group(2)):
            line = m.group(1) + os.path.join(base, m.group(2)) + m.group(3) + "\n"
        for key, value in replace.items():
            m = re.match(r"^(\s*%s:\s*)([^#\n]*)(.*)$" % re.escape(key), line)
            if m:
                line = m.group(1) + str(value) + "\n"
        out.append(line)
    with open(dst_yaml, "w") as f:
        f.writelines(out)
    return dst_yaml


def thin(path, step_s):
    """Keeps the comment lines and one data row per step_s (and the last row)."""
    out, last, t_keep = [], None, None
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                out.append(line)
                continue
            t = float(line.split(None, 1)[0])
            last = line
            if t_keep is None or t >= t_keep - 1e-6:
                out.append(line)
                t_keep = (t_keep if t_keep is not None else t) + step_s
                last = None
    if last is not None:
        out.append(last)
    with open(path, "w") as f:
        f.writelines(out)


def prune(data):
    for name in PRUNE_DELETE:
        if os.path.exists(os.path.join(data, name)):
            os.remove(os.path.join(data, name))
    for est in ESTIMATORS:
        for name in PRUNE_DELETE_OUT:
            if os.path.exists(os.path.join(data, est, name)):
                os.remove(os.path.join(data, est, name))
        for name in PRUNE_THIN_OUT:
            thin(os.path.join(data, est, name), PRUNE_STEP_S)


def solver_line(out_dir):
    """iterations (the batch summary) / run time (timing.txt, docs/formats.md)."""
    text = open(os.path.join(out_dir, "summary.txt")).read()
    it = re.search(r"iterations: (\d+)", text)
    tm = re.search(r"run time: ([0-9.]+) s", open(os.path.join(out_dir, "timing.txt")).read())
    return (int(it.group(1)) if it else None, float(tm.group(1)) if tm else None)


def sim_experiment(args, apps, lines):
    lines.append("## Simulated routes, MEMS errors, paper protocol (drift MEAN %, l = 100 m)\n")
    lines.append("| dataset | seed | EKF drift MEAN % | batch drift MEAN % | batch / EKF | "
                 "EKF heading RMS deg | batch heading RMS deg | batch iterations | batch run time s |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    summary = []
    for name in DATASETS:
        ekf, batch = [], []
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            data = os.path.join(args.out, "sim", "%s_seed%d" % (name, seed))
            if os.path.exists(os.path.join(data, "pruned")):
                sys.exit("%s was pruned (--prune): its data are gone; remove it to rerun" % data)
            if not os.path.exists(os.path.join(data, "wheel_imu.yaml")):
                os.makedirs(data, exist_ok=True)
                run([os.path.join(apps, "wheelins_simulate"), "--config",
                     os.path.join(ROOT, "data", name, "simulation.yaml"), "--seed", str(seed),
                     "--output", data, "--minloglevel=1"], os.path.join(data, "simulate.log"))
            cfg = variant(os.path.join(data, "wheel_imu.yaml"),
                          os.path.join(data, "paper.yaml"), {"earth_rotation": "true"})
            s = {}
            for est in ESTIMATORS:
                out = os.path.join(data, est)
                run([os.path.join(apps, "wheelins_run"), "--config", cfg, "--estimator", est,
                     "--output", out, "--minloglevel=1"], os.path.join(data, est + ".log"))
                s[est] = json.load(open(os.path.join(out, "scores.json")))
            it, tm = solver_line(os.path.join(data, "batch"))
            if args.prune:
                prune(data)
                open(os.path.join(data, "pruned"), "w").close()
            e, b = s["ekf"]["drift_mean_pct"], s["batch"]["drift_mean_pct"]
            ekf.append(e)
            batch.append(b)
            lines.append("| %s | %d | %.3f | %.3f | %.2f | %.3f | %.3f | %s | %s |" % (
                name, seed, e, b, b / e, s["ekf"]["heading_rms_deg"], s["batch"]["heading_rms_deg"],
                it, "%.1f" % tm if tm is not None else "n/a"))
            print(lines[-1], flush=True)
        summary.append((name, ekf, batch))
    lines.append("")
    lines.append("| dataset | EKF mean (seed std) % | batch mean (seed std) % | ratio of means |")
    lines.append("|---|---|---|---|")
    for name, ekf, batch in summary:
        sd = lambda x: statistics.stdev(x) if len(x) > 1 else 0.0
        lines.append("| %s | %.3f (%.3f) | %.3f (%.3f) | %.2f |" % (
            name, statistics.mean(ekf), sd(ekf), statistics.mean(batch), sd(batch),
            statistics.mean(batch) / statistics.mean(ekf)))
    lines.append("")


def wid_experiment(args, apps, lines):
    if not os.path.isdir(args.wid):
        lines.append("WID: %s not found, skipped.\n" % args.wid)
        return
    lines.append("## WID rear hubs, yaw-only fit (drift MEAN % l = 100 m; final error % of distance)\n")
    ests = args.wid_estimators.split(",")
    lines.append("| trial | IMU | distance m | " + " | ".join("%s drift %%" % e for e in ests) + " | " +
                 " | ".join("%s final %%" % e for e in ests) + " |")
    lines.append("|---|---|---|" + "---|" * (2 * len(ests)))
    for trial in WID_TRIALS:
        for imu in WID_REAR_HUBS:
            ds = os.path.join(args.out, "wid", "%s_%s" % (trial, imu))
            os.makedirs(ds, exist_ok=True)
            if not os.path.exists(os.path.join(ds, "config.yaml")):
                run([os.path.join(apps, "wheelins_import_wid"), "--trial", os.path.join(args.wid, trial),
                     "--imu", imu, "--output", ds], os.path.join(ds, "import.log"))
            s = {}
            for est in ests:
                out = os.path.join(ds, est)
                run([os.path.join(apps, "wheelins_run"), "--config", os.path.join(ds, "config.yaml"),
                     "--estimator", est, "--output", out, "--minloglevel=1"],
                    os.path.join(ds, est + ".log"))
                js = os.path.join(ds, "score_%s.json" % est)
                run([os.path.join(apps, "wheelins_score"), "--estimate", os.path.join(out, "traj.txt"),
                     "--truth", os.path.join(ds, "truth.txt"), "--config", os.path.join(ds, "config.yaml"),
                     "--align", "yaw", "--increment", "100", "--json", js],
                    os.path.join(ds, "score_%s.log" % est))
                s[est] = json.load(open(js))
            lines.append("| %s | %s | %.0f | " % (trial, imu, s[ests[0]]["distance_m"]) +
                         " | ".join("%.3f" % s[e]["drift_mean_pct"] for e in ests) + " | " +
                         " | ".join("%.3f" % s[e]["horizontal_final_pct"] for e in ests) + " |")
            print(lines[-1], flush=True)
    lines.append("")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    p.add_argument("--out", default="/tmp/wheelins_smoother_experiments")
    p.add_argument("--seeds", type=int, default=5, help="number of seeds")
    p.add_argument("--first_seed", type=int, default=1)
    p.add_argument("--prune", action="store_true",
                   help="keep only the scored and smoother_bound.py inputs of each seed, thinned")
    p.add_argument("--only", default="sim,wid")
    p.add_argument("--wid", default=os.path.join(ROOT, "..", "shared", "data", "wid"))
    p.add_argument("--wid_estimators", default="ekf,batch",
                   help="wheelins_run --estimator values compared on WID (e.g. ekf,batch,smoother)")
    args = p.parse_args()
    apps = os.path.join(os.path.abspath(args.build), "apps")
    os.makedirs(args.out, exist_ok=True)
    lines = ["# Batch smoother vs EKF (scripts/smoother_experiments.py)\n"]
    only = set(args.only.split(","))
    if "sim" in only:
        sim_experiment(args, apps, lines)
    if "wid" in only:
        wid_experiment(args, apps, lines)
    text = "\n".join(lines) + "\n"
    print(text)
    with open(os.path.join(args.out, "results.md"), "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
