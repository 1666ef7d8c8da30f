#!/usr/bin/python3
"""The EKF with the original Wheel-INS program's own tuning (issue 12, item 3).

    /usr/bin/python3 scripts/original_tuning_experiments.py [--build build/release]
        [--out /tmp/wheelins_original_tuning] [--routes robot-track1,car-track3]
        [--seeds 1-20] [--max_bias 500] [--max_grade 5] [--max_scale 0] [--jobs 2] [--keep]

For every route and seed: the route's definition (data/<route>/simulation.yaml)
with that seed, explicit gyro turn-on biases (`wheel_imu.gyro_bias`, each axis
uniform in +-max_bias deg/h, drawn from the seed; with --max_scale also the
gyro scale factors, `wheel_imu.gyro_scale`) and a start on a grade
(a hill whose extremum, uniform in +-max_grade deg, is at s = 0:
`route.hills` group [-L/3, L, grade], L = 300 m, docs/datasets.md), simulated
into OUT with `wheelins_simulate`. Two runs of `wheelins_run --estimator ekf`
on the same data:

  original  the written `wheelins_original.yaml` (original layout: 1 s static
            alignment, Euler angles 0, Earth rotation ignored as the original
            program does) with the original program's shipped tuning of
            config/robot.yaml (imunoise arw 1.2 deg/sqrt(h), vrw 6 m/s/sqrt(h),
            gbstd 50 deg/h, abstd 2000 mGal, gsstd 50 ppm, asstd 500 ppm,
            corrtime 1 h; ODO_std [0.035, 0.02, 0.02], ODO_dt 0.5 as written);
  original-no-inflation  the same with `ekf: {inflation_after_rejections: 0}`
            (the behaviour before the consistency inflation, docs/ekf.md);
  native    the written `wheel_imu.yaml` (the simulation's sensor class, the
            true installation, Earth rotation as in the data).

Each is scored with `wheelins_score --estimate_frame vehicle --align start`
(paper drift rate, l = 100 m; vehicle heading RMS). A run "diverged" when the
divergence monitor fired (exit status 3). Printed and written to
OUT/results.md (per run) and OUT/summary.md (distribution per route and
config). The data of a seed are deleted after its runs unless --keep.
"""
import argparse
import concurrent.futures
import json
import os
import random
import re
import shutil
import subprocess
import sys

import numpy as np
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHIPPED_TUNING = {"arw": 1.2, "vrw": 6, "gbstd": 50, "abstd": 2000, "gsstd": 50, "asstd": 500,
                  "corrtime": 1.0}
GRADE_HILL_LENGTH = 300.0  # [m]; the bump's extremum is at a third of it


def run(cmd, log, ok=(0,)):
    with open(log, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, text=True)
    if r.returncode not in ok:
        raise SystemExit("failed (%d): %s, see %s" % (r.returncode, " ".join(cmd), log))
    return r.returncode


def absolute(node, base):
    """Paths of a simulation definition made absolute (it is written elsewhere)."""
    for section, key in (("route", "kml"), ("speed", "record")):
        v = node.get(section, {}).get(key)
        if v and not os.path.isabs(v):
            node[section][key] = os.path.normpath(os.path.join(base, v))
    return node


def definition(route, seed, max_bias, max_grade, max_scale=0.0):
    src = os.path.join(ROOT, "data", route, "simulation.yaml")
    with open(src) as f:
        d = absolute(yaml.safe_load(f), os.path.dirname(src))
    rng = random.Random("%s/%d" % (route, seed))
    bias = [round(rng.uniform(-max_bias, max_bias), 1) for _ in range(3)]
    grade = round(rng.uniform(-max_grade, max_grade), 2)
    d["seed"] = seed
    d["wheel_imu"]["gyro_bias"] = bias
    if max_scale > 0.0:  # the gyro turn-on scale factors too (else the class draw)
        d["wheel_imu"]["gyro_scale"] = [round(rng.uniform(-max_scale, max_scale), 1)
                                        for _ in range(3)]
    hills = d["route"].get("hills", [])
    d["route"]["hills"] = [-GRADE_HILL_LENGTH / 3.0, GRADE_HILL_LENGTH, grade] + hills
    return d, bias, grade


def original_config(src, dst, ekf=None):
    with open(src) as f:
        c = yaml.safe_load(f)
    base = os.path.dirname(os.path.abspath(src))
    c["imupath"] = os.path.join(base, c["imupath"])
    c["imunoise"].update(SHIPPED_TUNING)
    if ekf:
        c["ekf"] = ekf
    with open(dst, "w") as f:
        yaml.safe_dump(c, f, sort_keys=False)


def summary_counts(path):
    """Wheel-update counts of summary.txt (wheelins_run)."""
    for line in open(path):
        m = re.search(r"wheel-speed/NHC updates: (\d+) accepted \((\d+) forced.*?, (\d+) rejected",
                      line)
        if m:
            inflated = re.search(r"(\d+) after inflating P", line)
            return {"accepted": int(m.group(1)), "forced": int(m.group(2)),
                    "rejected": int(m.group(3)),
                    "inflated": int(inflated.group(1)) if inflated else 0}
    return {}


def one(apps, out, route, seed, args):
    d, bias, grade = definition(route, seed, args.max_bias, args.max_grade, args.max_scale)
    sdir = os.path.join(out, "%s-s%d" % (route, seed))
    os.makedirs(sdir, exist_ok=True)
    defn = os.path.join(sdir, "simulation.yaml")
    with open(defn, "w") as f:
        yaml.safe_dump(d, f, sort_keys=False)
    data = os.path.join(sdir, "data")
    run([os.path.join(apps, "wheelins_simulate"), "--config", defn, "--output", data],
        os.path.join(sdir, "simulate.log"))
    with open(os.path.join(data, "sensor_truth.yaml")) as f:
        # the realised gyro scale factor of the axle (IMU x, the original
        # layout's axle) [ppm] at the first sample
        axle_scale = yaml.safe_load(f)["wheel_imu"]["gyro"]["scale"][0]
    rows = []
    configs = {"original": os.path.join(sdir, "original.yaml"),
               "original-no-inflation": os.path.join(sdir, "original_no_inflation.yaml"),
               "native": os.path.join(data, "wheel_imu.yaml")}
    original_config(os.path.join(data, "wheelins_original.yaml"), configs["original"])
    original_config(os.path.join(data, "wheelins_original.yaml"),
                    configs["original-no-inflation"], {"inflation_after_rejections": 0})
    for name, cfg in configs.items():
        rdir = os.path.join(sdir, name)
        shutil.rmtree(rdir, ignore_errors=True)
        rc = run([os.path.join(apps, "wheelins_run"), "--config", cfg, "--estimator", "ekf",
                  "--output", rdir, "--progress", "off"], os.path.join(sdir, name + ".log"),
                 ok=(0, 3))
        js = os.path.join(rdir, "score.json")
        run([os.path.join(apps, "wheelins_score"), "--estimate", os.path.join(rdir, "vehicle.txt"),
             "--truth", os.path.join(data, "truth.txt"), "--estimate_frame", "vehicle",
             "--align", "start", "--json", js], os.path.join(sdir, name + "_score.log"))
        with open(js) as f:
            s = json.load(f)
        row = {"route": route, "seed": seed, "config": name, "bias": bias, "grade": grade,
               "axle_scale": axle_scale,
               "diverged": rc == 3, "drift": s["drift_mean_pct"],
               "heading_rms": s["heading_rms_deg"]}
        row.update(summary_counts(os.path.join(rdir, "summary.txt")))
        rows.append(row)
    if not args.keep:
        shutil.rmtree(data, ignore_errors=True)
        for name in configs:
            shutil.rmtree(os.path.join(sdir, name), ignore_errors=True)
    return rows


def seeds(text):
    a, _, b = text.partition("-")
    return list(range(int(a), int(b or a) + 1))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    p.add_argument("--out", default="/tmp/wheelins_original_tuning")
    p.add_argument("--routes", default="robot-track1,car-track3")
    p.add_argument("--seeds", default="1-20")
    p.add_argument("--max_bias", type=float, default=500.0, help="deg/h per axis")
    p.add_argument("--max_grade", type=float, default=5.0, help="deg at the start")
    p.add_argument("--max_scale", type=float, default=0.0,
                   help="> 0: gyro turn-on scale factors uniform in +-this [ppm] per axis "
                        "(wheel_imu.gyro_scale) instead of the class draw (1000 ppm std)")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--keep", action="store_true", help="keep the data and outputs")
    args = p.parse_args()
    apps = os.path.join(args.build, "apps")
    os.makedirs(args.out, exist_ok=True)
    jobs = [(r, s) for r in args.routes.split(",") for s in seeds(args.seeds)]
    rows = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as ex:
        futures = [ex.submit(one, apps, args.out, r, s, args) for r, s in jobs]
        for fut in futures:
            for row in fut.result():
                rows.append(row)
                print("%-13s seed %3d %-21s bias %-24s axle scale %6.0f ppm grade %6.2f  drift %.3f %%  heading RMS "
                      "%.2f deg  wheel %d/%d rejected, %d forced, %d inflated%s" %
                      (row["route"], row["seed"], row["config"], row["bias"],
                       row["axle_scale"], row["grade"],
                       row["drift"], row["heading_rms"], row.get("rejected", -1),
                       row.get("accepted", -1), row.get("forced", -1),
                       row.get("inflated", 0), "  DIVERGED" if row["diverged"] else ""), flush=True)
    lines = ["| route | seed | gyro turn-on bias [deg/h] | axle gyro scale [ppm] | start grade [deg] | "
             "config | drift [%] | "
             "heading RMS [deg] | wheel updates rejected / forced / inflated | diverged |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| %s | %d | %s | %.0f | %.2f | %s | %.3f | %.2f | %d / %d / %d | %s |" %
                     (r["route"], r["seed"], r["bias"], r["axle_scale"], r["grade"], r["config"],
                      r["drift"],
                      r["heading_rms"], r.get("rejected", -1), r.get("forced", -1),
                      r.get("inflated", 0), "yes" if r["diverged"] else "no"))
    with open(os.path.join(args.out, "results.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    summ = ["| route | config | runs | diverged | runs with a rejection | drift mean / median / "
            "max [%] | heading RMS mean / median / max [deg] |", "|---|---|---|---|---|---|---|"]
    for route in args.routes.split(","):
        for name in ("original", "original-no-inflation", "native"):
            sel = [r for r in rows if r["route"] == route and r["config"] == name]
            if not sel:
                continue
            dr = np.array([r["drift"] for r in sel])
            hd = np.array([r["heading_rms"] for r in sel])
            summ.append("| %s | %s | %d | %d | %d | %.3f / %.3f / %.3f | %.2f / %.2f / %.2f |" %
                        (route, name, len(sel), sum(r["diverged"] for r in sel),
                         sum(r.get("rejected", 0) > 0 for r in sel), dr.mean(), np.median(dr),
                         dr.max(), hd.mean(), np.median(hd), hd.max()))
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write("\n".join(summ) + "\n")
    print("\n".join(summ))
    return 1 if any(r["diverged"] for r in rows if r["config"] != "original-no-inflation") else 0


if __name__ == "__main__":
    sys.exit(main())
