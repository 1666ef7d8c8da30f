#!/usr/bin/python3
"""Simulated calibration experiments (docs/calibration.md, issue 10).

For each route (robot-track1, car-track3; shortened with --duration), seed and
installation variant: simulate into /tmp/calib/sim/<case>, write a config with a
wrong installation (mount 0, lever arm 0, radius +3 %), run wheelins_calibrate
with the truth file as the wheel-centre reference, compare with the true
installation, and run the EKF (wheelins_run) with calibrated.yaml and with the
true config (horizontal final error / distance, scores.json).

  /usr/bin/python3 scripts/calibration_experiments.py --build build/calib [--out /tmp/calib/exp]
"""
import argparse
import json
import math
import os
import re
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# (route, duration [s], seed, mount_pitch, mount_heading, lever arm)
CASES = [
    ("robot-track1", 300, 1, 5.0, -5.0, [-0.015, 0.01, 0.01]),
    ("robot-track1", 300, 2, -5.0, 5.0, [0.02, -0.015, 0.01]),
    ("robot-track1", 300, 3, 2.5, -4.5, [-0.015, 0.005, 0.005]),
    ("robot-track1", 300, 4, -1.0, 3.0, [0.01, 0.02, -0.01]),
    ("robot-track1", 300, 5, 0.5, -0.5, [-0.01, -0.01, 0.02]),
    ("car-track3", 600, 1, 5.0, -5.0, [-0.015, 0.01, 0.01]),
    ("car-track3", 600, 2, -5.0, 5.0, [0.02, -0.015, 0.01]),
    ("car-track3", 600, 3, 1.32, 0.8, [-0.01, 0.01, -0.01]),
    ("car-track3", 600, 4, -3.0, 2.0, [0.01, 0.02, -0.015]),
    ("car-track3", 600, 5, 4.0, 1.0, [-0.02, -0.01, 0.015]),
]


def definition(route, seed, pitch, heading, lever):
    src = os.path.join(ROOT, "data", route, "simulation.yaml")
    text = open(src).read()
    base = os.path.dirname(src)
    text = re.sub(r"(\s(?:kml|record):\s*)(\S+)",
                  lambda m: m.group(1) + os.path.normpath(os.path.join(base, m.group(2))), text)
    block = text[text.index("\nwheel_imu:"):]
    block_end = block.index("\nbody_imu:")
    wheel = block[:block_end]
    new = re.sub(r"mount_pitch:\s*\S+", "mount_pitch: %g" % pitch, wheel)
    new = re.sub(r"mount_heading:\s*\S+", "mount_heading: %g" % heading, new)
    new = re.sub(r"lever_arm:\s*\[[^\]]*\]", "lever_arm: [%g, %g, %g]" % tuple(lever), new)
    return text.replace(wheel, new)


def wrong_config(true_cfg, path):
    text = open(true_cfg).read()
    inst = text[text.index("\ninstallation:"):]
    r = float(re.search(r"wheel_radius:\s*(\S+)", inst).group(1))
    new = re.sub(r"mount_pitch:\s*\S+", "mount_pitch: 0", inst)
    new = re.sub(r"mount_heading:\s*\S+", "mount_heading: 0", new)
    new = re.sub(r"lever_arm:\s*\[[^\]]*\]", "lever_arm: [0, 0, 0]", new)
    new = re.sub(r"wheel_radius:\s*\S+", "wheel_radius: %.6f" % (1.03 * r), new)
    open(path, "w").write(text.replace(inst, new))


def truth_installation(cfg):
    inst = open(cfg).read().split("\ninstallation:")[1]
    num = lambda k: float(re.search(k + r":\s*(\S+)", inst).group(1))
    lever = [float(x) for x in re.search(r"lever_arm:\s*\[([^\]]*)\]", inst).group(1).split(",")]
    return {"mount_pitch_deg": num("mount_pitch"), "mount_heading_deg": num("mount_heading"),
            "lever_arm_m": lever, "radius_m": num("wheel_radius")}


def drift(build, cfg, out):
    p = subprocess.run([os.path.join(build, "apps", "wheelins_run"), "--config", cfg, "--output", out,
                        "--progress", "off"], capture_output=True)
    if p.returncode != 0:  # e.g. the EKF diverges with the wrong installation
        return float("nan")
    s = json.load(open(os.path.join(out, "scores.json")))
    return s["horizontal_final_pct"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "calib"))
    ap.add_argument("--out", default="/tmp/calib/exp")
    args = ap.parse_args()
    rows = []
    for route, duration, seed, pitch, heading, lever in CASES:
        case = "%s-s%d" % (route, seed)
        d = os.path.join(args.out, case)
        os.makedirs(d, exist_ok=True)
        sim = os.path.join(d, "sim")
        open(os.path.join(d, "simulation.yaml"), "w").write(definition(route, seed, pitch, heading, lever))
        subprocess.run([os.path.join(args.build, "apps", "wheelins_simulate"), "--config",
                        os.path.join(d, "simulation.yaml"), "--output", sim, "--seed", str(seed),
                        "--duration", str(duration)], check=True, capture_output=True)
        true_cfg = os.path.join(sim, "wheel_imu.yaml")
        wrong = os.path.join(sim, "wrong.yaml")
        wrong_config(true_cfg, wrong)
        t0 = time.time()
        subprocess.run([os.path.join(args.build, "apps", "wheelins_calibrate"), "--config", wrong,
                        "--reference", os.path.join(sim, "truth.txt"), "--output",
                        os.path.join(d, "cal")], check=True, capture_output=True)
        seconds = time.time() - t0
        cal = json.load(open(os.path.join(d, "cal", "calibration.json")))
        truth = truth_installation(true_cfg)
        row = {"case": case, "seconds": seconds, "unobservable": cal["unobservable"], "z": {}, "err": {}}
        for name in ["mount_pitch_deg", "mount_heading_deg", "radius_m"]:
            e = cal[name] - truth[name]
            row["err"][name] = e
            row["z"][name] = e / cal[name + "_std"]
        for k in range(3):
            name = "lever_arm_m[%d]" % k
            e = cal["lever_arm_m"][k] - truth["lever_arm_m"][k]
            row["err"][name] = e
            row["z"][name] = e / cal["lever_arm_m_std"][k]
        row["drift_true"] = drift(args.build, true_cfg, os.path.join(d, "ekf_true"))
        row["drift_cal"] = drift(args.build, os.path.join(d, "cal", "calibrated.yaml"),
                                 os.path.join(d, "ekf_cal"))
        row["drift_wrong"] = drift(args.build, wrong, os.path.join(d, "ekf_wrong"))
        rows.append(row)
        print(json.dumps(row), flush=True)
    json.dump(rows, open(os.path.join(args.out, "results.json"), "w"), indent=1)
    # Summary.
    zs = {}
    for r in rows:
        for n, z in r["z"].items():
            if n not in r["unobservable"]:
                zs.setdefault(n, []).append(z)
    print("| parameter | max abs error | RMS error/sigma | max abs error/sigma | n |")
    print("|---|---|---|---|---|")
    for n, z in zs.items():
        errs = [abs(r["err"][n]) for r in rows if n not in r["unobservable"]]
        print("| %s | %.4g | %.2f | %.2f | %d |" % (n, max(errs), math.sqrt(sum(x * x for x in z) / len(z)),
                                                     max(abs(x) for x in z), len(z)))
    print("| case | calib time [s] | unobservable | EKF final drift true / calibrated / wrong [%] |")
    print("|---|---|---|---|")
    for r in rows:
        print("| %s | %.1f | %s | %.3f / %.3f / %.3f |" % (r["case"], r["seconds"], ", ".join(r["unobservable"]),
                                                            r["drift_true"], r["drift_cal"], r["drift_wrong"]))


if __name__ == "__main__":
    main()
