#!/usr/bin/python3
"""The calibration against a GNSS reference (docs/calibration.md "GNSS
reference", issue 19 item 8) beside the wheel-centre reference and the
self-calibration, on simulated data with the true installation known.

For each route and seed: wheelins_simulate (seed of the flag) into
OUT/<route>-s<seed>/sim, the config made wrong as in
calibration_experiments.py (mount 0, lever arm 0, radius +3 %; its
wheel_imu_gnss.yaml, so that the gnss: section gives the antenna lever arm
and the origin), then wheelins_calibrate with each reference mode:

  gnss          the sim's gnss.txt, the antenna lever arm given (config)
  gnss_est      the same, the antenna lever arm estimated from 0,0,0
  gnss_unaided  as gnss, --gnss_front_end=false (the front end dead-reckons)
  wheel_centre  the sim's truth.txt (the wheel centre's trajectory)
  wheel_centre_unaligned  the same, --align_guess=false (issue 21's start)
  none          self-calibration

One JSON line per run on stdout: the errors against the truth (mount
pitch/heading [deg], lever arm [m], radius [%], antenna lever arm [m] when
estimated), their std, iterations, termination, initial and final cost,
the front end's largest error, wall time.

  /usr/bin/python3 scripts/calibration_gnss.py --build build --out /tmp/calgnss \\
      --routes car-track3,robot-track1 --seeds 1,2,3 [--modes gnss,gnss_est,...] > runs.jsonl
  /usr/bin/python3 scripts/calibration_gnss.py --table runs.jsonl

An existing OUT/<route>-s<seed>/sim (e.g. a simulation with other sensor
errors, docs/calibration.md) is used as it is.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from calibration_experiments import ROOT, truth_installation, wrong_config  # noqa: E402

MODES = ["gnss", "gnss_est", "gnss_unaided", "wheel_centre", "wheel_centre_unaligned", "none"]


def antenna_lever_arm(cfg):
    """The gnss: section's lever_arm of a generated config."""
    section = open(cfg).read().split("\ngnss:")[1]
    return [float(x) for x in re.search(r"lever_arm:\s*\[([^\]]*)\]", section).group(1).split(",")]


def calibrate(build, sim, wrong, mode, out):
    cmd = [os.path.join(build, "apps", "wheelins_calibrate"), "--config", wrong, "--output", out,
           "--progress", "off"]
    if mode.startswith("gnss"):
        cmd += ["--reference", os.path.join(sim, "gnss.txt")]
    if mode == "gnss_est":
        cmd += ["--estimate_antenna_lever_arm", "--antenna_lever_arm", "0,0,0"]
    if mode == "gnss_unaided":
        cmd += ["--gnss_front_end=false"]
    if mode.startswith("wheel_centre"):
        cmd += ["--reference", os.path.join(sim, "truth.txt")]
    if mode == "wheel_centre_unaligned":
        cmd += ["--align_guess=false"]
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    seconds = time.time() - t0
    if p.returncode != 0:
        return {"failed": p.stderr.strip().splitlines()[-1:]}, seconds
    return json.load(open(os.path.join(out, "calibration.json"))), seconds


def row(case, mode, cal, seconds, truth, antenna):
    r = {"case": case, "mode": mode, "seconds": round(seconds, 1)}
    if "failed" in cal:
        r["failed"] = cal["failed"]
        return r
    r["err"] = {
        "mount_pitch_deg": cal["mount_pitch_deg"] - truth["mount_pitch_deg"],
        "mount_heading_deg": cal["mount_heading_deg"] - truth["mount_heading_deg"],
        "lever_arm_mm": [1e3 * (a - b) for a, b in zip(cal["lever_arm_m"], truth["lever_arm_m"])],
        "radius_pct": 100.0 * (cal["radius_m"] / truth["radius_m"] - 1.0),
    }
    r["std"] = {"mount_pitch_deg": cal["mount_pitch_deg_std"],
                "mount_heading_deg": cal["mount_heading_deg_std"],
                "lever_arm_mm": [1e3 * s for s in cal["lever_arm_m_std"]],
                "radius_pct": 100.0 * cal["radius_m_std"] / truth["radius_m"]}
    if cal.get("antenna_lever_arm_estimated"):
        r["err"]["antenna_mm"] = [1e3 * (a - b) for a, b in zip(cal["antenna_lever_arm_m"], antenna)]
        r["std"]["antenna_mm"] = [1e3 * s for s in cal["antenna_lever_arm_m_std"]]
    for k in ["iterations", "termination", "initial_cost", "final_cost", "guess_max_error_m",
              "unobservable"]:
        r[k] = cal[k]
    return r


def table(paths):
    """The markdown table of docs/calibration.md from the JSON lines in `paths`."""
    print("| case | reference | mount pitch / heading error [deg] | lever arm error x / y / z [mm] "
          "| radius error [%] | antenna lever arm error [mm] (std) | front end's largest error [m] "
          "| initial cost | iterations | wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for path in paths:
        for line in open(path):
            if not line.startswith("{"):
                continue
            r = json.loads(line)
            if "failed" in r:
                print("| %s | %s | failed: %s |" % (r["case"], r["mode"], r["failed"]))
                continue
            e, s = r["err"], r["std"]
            ant = "-"
            if "antenna_mm" in e:
                ant = "%s (%s)" % (" / ".join("%+.0f" % x for x in e["antenna_mm"]),
                                   " / ".join("%.0f" % x for x in s["antenna_mm"]))
            print("| %s | %s | %+.3f / %+.3f | %s | %+.4f | %s | %.2f | %.1e | %d %s | %.0f |" % (
                r["case"], r["mode"], e["mount_pitch_deg"], e["mount_heading_deg"],
                " / ".join("%+.2f" % x for x in e["lever_arm_mm"]), e["radius_pct"], ant,
                r["guess_max_error_m"], r["initial_cost"], r["iterations"],
                "" if r["termination"] == "CONVERGENCE" else r["termination"], r["seconds"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--table", nargs="+", help="print the markdown table of these JSON-line files and stop")
    ap.add_argument("--build")
    ap.add_argument("--out")
    ap.add_argument("--routes", default="car-track3,robot-track1")
    ap.add_argument("--seeds", default="1")
    ap.add_argument("--modes", default=",".join(MODES))
    args = ap.parse_args()
    if args.table:
        table(args.table)
        return
    if not args.build or not args.out:
        ap.error("--build and --out are required")
    for route in args.routes.split(","):
        for seed in args.seeds.split(","):
            case = "%s-s%s" % (route, seed)
            d = os.path.join(args.out, case)
            sim = os.path.join(d, "sim")
            if not os.path.exists(os.path.join(sim, "wheel_imu_gnss.yaml")):
                subprocess.run([os.path.join(args.build, "apps", "wheelins_simulate"), "--config",
                                os.path.join(ROOT, "data", route, "simulation.yaml"), "--seed", seed,
                                "--output", sim], check=True, capture_output=True)
            true_cfg = os.path.join(sim, "wheel_imu_gnss.yaml")
            wrong = os.path.join(sim, "wrong.yaml")
            wrong_config(true_cfg, wrong)
            truth = truth_installation(true_cfg)
            antenna = antenna_lever_arm(true_cfg)
            for mode in args.modes.split(","):
                cal, seconds = calibrate(args.build, sim, wrong, mode, os.path.join(d, mode))
                print(json.dumps(row(case, mode, cal, seconds, truth, antenna)), flush=True)


if __name__ == "__main__":
    main()
