#!/usr/bin/python3
"""Simulated calibration experiments (docs/calibration.md, issue 10).

For each route (robot-track1, car-track3; whole, or shortened with
--short), seed and installation variant: simulate into OUT/<case>/sim, write a
config with a wrong installation (mount 0, lever arm 0, radius +3 %), run
wheelins_calibrate with the truth file as the wheel-centre reference, compare
with the true installation (error / std for the reported, honest, std and for
the white-noise std), and run the EKF (wheelins_run) with calibrated.yaml, the
true config and the wrong one (horizontal final error / distance, scores.json).
The simulated data and the EKF outputs are deleted after each case (--keep
keeps them).

  /usr/bin/python3 scripts/calibration_experiments.py --build build/rel [--out /tmp/calib2/exp]
      [--routes robot-track1,car-track3] [--short] [--no_ekf]
  # ablation of the car's motion effects (vehicle.slip_gain, route.roughness,
  # route.nhc, sensor errors) on one car case:
  /usr/bin/python3 scripts/calibration_experiments.py --build build/rel --ablation [--short]
  # the EKF with the true and the calibrated installation again, the calibrated
  # mount against the gyro's apparent spin axis, and the EKF's drift with the
  # true installation moved K times by half the calibrated std:
  /usr/bin/python3 scripts/calibration_experiments.py --build build/rel --out OUT --ekf_only [--sensitivity K]
  # WID (real data): import the hub IMUs (IMU3, IMU4) and their radial IMUs of
  # each trial, self-calibrate, compare with the importer's estimates:
  /usr/bin/python3 scripts/calibration_experiments.py --build build/rel --wid trial02,trial04,trial08
"""
import argparse
import json
import math
import os
import random
import re
import shutil
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# (route, duration [s] with --short, seed, mount_pitch, mount_heading, lever arm)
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


# Ablation variants: (name, [(regex, replacement)] on the simulation
# definition, extra wheelins_simulate flags).
ABLATION = [
    ("base", [], []),
    ("no_slip", [(r"slip_gain:\s*\S+", "slip_gain: 0")], []),
    ("no_roughness", [(r"(roughness:\s*\n\s*pitch:)\s*\S+(\s*#[^\n]*)?\n(\s*roll:)\s*\S+",
                       r"\1 0\n\3 0")], []),
    ("no_nhc", [(r"(nhc:\s*\n\s*lateral:)\s*\S+(\s*#[^\n]*)?\n(\s*vertical:)\s*\S+",
                 r"\1 0\n\3 0")], []),
    ("no_sensor_errors", [], ["--no_errors"]),
    ("none", [(r"slip_gain:\s*\S+", "slip_gain: 0"),
              (r"(roughness:\s*\n\s*pitch:)\s*\S+(\s*#[^\n]*)?\n(\s*roll:)\s*\S+", r"\1 0\n\3 0"),
              (r"(nhc:\s*\n\s*lateral:)\s*\S+(\s*#[^\n]*)?\n(\s*vertical:)\s*\S+", r"\1 0\n\3 0")],
     ["--no_errors"]),
]
# One sensor error type left out of the wheel IMU (docs/datasets.md *_error_terms).
_TERMS = "bias_turn_on,bias_drift,scale_turn_on,scale_drift,white_noise"
ABLATION += [
    ("no_gyro_nonorthogonality", [(r"(wheel_radius:[^\n]*\n\s*sensor: mems)",
                                   r"\1\n  gyro_error_terms: " + _TERMS)], []),
    ("no_accel_nonorthogonality", [(r"(wheel_radius:[^\n]*\n\s*sensor: mems)",
                                    r"\1\n  accel_error_terms: " + _TERMS)], []),
]
# Without any of those: the route's hills, the Earth's rotation.
ABLATION += [
    ("none_flat", ABLATION[5][1] + [(r"hills:\s*\[(?:[^\]#]|#[^\n]*\n)*\]", "hills: []")], ["--no_errors"]),
    ("none_no_earth_rotation", ABLATION[5][1] + [(r"earth_rotation:\s*true", "earth_rotation: false")],
     ["--no_errors"]),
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
    after = re.search(r"\n[A-Za-z_]", inst[1:])  # the next section (e.g. gnss:) keeps its keys
    inst = inst[:after.start() + 1] if after else inst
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


EKF_SCORES = ["horizontal_final_pct", "horizontal_rms_m", "drift_mean_pct"]


def ekf_scores(build, cfg, out):
    """wheelins_run's scores.json (EKF_SCORES); nan when it fails (e.g. the EKF
    diverges with the wrong installation)."""
    p = subprocess.run([os.path.join(build, "apps", "wheelins_run"), "--config", cfg, "--output", out,
                        "--progress", "off"], capture_output=True)
    if p.returncode != 0:
        return {k: float("nan") for k in EKF_SCORES}
    s = json.load(open(os.path.join(out, "scores.json")))
    return {k: s[k] for k in EKF_SCORES}


def drift(build, cfg, out):
    return ekf_scores(build, cfg, out)["horizontal_final_pct"]


def gyro_apparent_mount(sim):
    """The mount angles [deg] of the gyro's apparent spin axis: the true axle
    a^b = C_w^b e_x seen through the simulated gyro's realised scale and
    non-orthogonality, a' = (I + diag(s) + N) a (sensor_truth.yaml), with the
    mount read back as C_b^w = Rz(psi) Ry(theta) C_b^w0 (conventions.h):
    a^w0 = C_b^w0 a' = (cos th cos psi, -sin psi, sin th cos psi)."""
    truth = open(os.path.join(sim, "sensor_truth.yaml")).read()
    gyro = truth.split("wheel_imu:")[1].split("body_imu:")[0].split("gyro:")[1].split("accel:")[0]
    N = json.loads(re.search(r"nonorthogonality:\s*(\[\[.*?\]\])", gyro).group(1))
    scale = [1e-6 * x for x in json.loads(re.search(r"scale:\s*(\[[^\]]*\])", gyro).group(1))]
    inst = open(os.path.join(sim, "wheel_imu.yaml")).read().split("\ninstallation:")[1]
    C = json.loads(re.search(r"C_w0_b:\s*(\[\[.*?\]\])", inst).group(1))  # C_w0_b: b -> w0
    th = math.radians(float(re.search(r"mount_pitch:\s*(\S+)", inst).group(1)))
    ps = math.radians(float(re.search(r"mount_heading:\s*(\S+)", inst).group(1)))
    a_w0 = [math.cos(th) * math.cos(ps), -math.sin(ps), math.sin(th) * math.cos(ps)]
    a_b = [sum(C[r][c] * a_w0[r] for r in range(3)) for c in range(3)]  # C_w0_b^T a^w0
    m = [[(1.0 + scale[r] if r == c else 0.0) + N[r][c] for c in range(3)] for r in range(3)]
    ap_b = [sum(m[r][c] * a_b[c] for c in range(3)) for r in range(3)]
    ap = [sum(C[r][c] * ap_b[c] for c in range(3)) for r in range(3)]
    norm = math.sqrt(sum(x * x for x in ap))
    ap = [x / norm for x in ap]
    return math.degrees(math.atan2(ap[2], ap[0])), math.degrees(-math.asin(ap[1]))


def perturbed_config(true_cfg, path, rng, std):
    """The true config with its mount and wheel-plane lever arm moved by
    Gaussian draws of std (deg, m) (the axle component and radius kept)."""
    text = open(true_cfg).read()
    inst = text[text.index("\ninstallation:"):]
    num = lambda k: float(re.search(k + r":\s*(\S+)", inst).group(1))
    lever = [float(x) for x in re.search(r"lever_arm:\s*\[([^\]]*)\]", inst).group(1).split(",")]
    lever = [lever[0]] + [x + rng.gauss(0.0, s) for x, s in zip(lever[1:], std["lever"])]
    new = re.sub(r"mount_pitch:\s*\S+", "mount_pitch: %.9f" % (num("mount_pitch") + rng.gauss(0.0, std["pitch"])), inst)
    new = re.sub(r"mount_heading:\s*\S+", "mount_heading: %.9f" % (num("mount_heading") + rng.gauss(0.0, std["heading"])), new)
    new = re.sub(r"lever_arm:\s*\[[^\]]*\]", "lever_arm: [%.9f, %.9f, %.9f]" % tuple(lever), new)
    open(path, "w").write(text.replace(inst, new))


def ekf_only(args, case, route, duration, seed, pitch, heading, lever):
    """Simulates the case again (deterministic) and runs the EKF with the true
    config and the calibrated.yaml an earlier run left in OUT/<case>/cal;
    compares the calibrated mount with the gyro's apparent spin axis; with
    --sensitivity K, also runs the EKF K times with the true installation moved
    by half the calibration's reported std (mount, wheel-plane lever arm): how
    much the EKF's drift changes for installations the calibration cannot tell
    from the truth."""
    d = os.path.join(args.out, case)
    sim = os.path.join(d, "sim")
    cmd = [os.path.join(args.build, "apps", "wheelins_simulate"), "--config",
           os.path.join(d, "simulation.yaml"), "--output", sim, "--seed", str(seed)]
    if args.short:
        cmd += ["--duration", str(duration)]
    subprocess.run(cmd, check=True, capture_output=True)
    true_cfg = os.path.join(sim, "wheel_imu.yaml")
    row = {"case": case, "ekf": {name: ekf_scores(args.build, cfg, os.path.join(d, "ekf_" + name)) for name, cfg in
                                 [("true", true_cfg), ("cal", os.path.join(d, "cal", "calibrated.yaml"))]}}
    cal = json.load(open(os.path.join(d, "cal", "calibration.json")))
    truth = truth_installation(true_cfg)
    ap = gyro_apparent_mount(sim)
    row["mount_err"] = [cal["mount_pitch_deg"] - truth["mount_pitch_deg"],
                        cal["mount_heading_deg"] - truth["mount_heading_deg"]]
    row["apparent_err"] = [ap[0] - truth["mount_pitch_deg"], ap[1] - truth["mount_heading_deg"]]
    if args.sensitivity:
        rng = random.Random(seed)
        std = {"pitch": 0.5 * cal["mount_pitch_deg_std"], "heading": 0.5 * cal["mount_heading_deg_std"],
               "lever": [0.5 * x for x in cal["lever_arm_m_std"][1:]]}
        drifts = []
        for k in range(args.sensitivity):
            path = os.path.join(sim, "perturbed.yaml")
            perturbed_config(true_cfg, path, rng, std)
            drifts.append(ekf_scores(args.build, path, os.path.join(d, "ekf_perturbed"))["drift_mean_pct"])
        row["perturbed_drift_mean_pct"] = drifts
    for sub in ["sim", "ekf_true", "ekf_cal", "ekf_perturbed"]:
        shutil.rmtree(os.path.join(d, sub), ignore_errors=True)
    print(json.dumps(row), flush=True)
    return row


def run_case(args, case, route, duration, seed, pitch, heading, lever, edits=(), sim_flags=()):
    d = os.path.join(args.out, case)
    os.makedirs(d, exist_ok=True)
    sim = os.path.join(d, "sim")
    text = definition(route, seed, pitch, heading, lever)
    for pattern, repl in edits:
        text, count = re.subn(pattern, repl, text)
        if count != 1:
            raise SystemExit("ablation edit %r matched %d times" % (pattern, count))
    open(os.path.join(d, "simulation.yaml"), "w").write(text)
    cmd = [os.path.join(args.build, "apps", "wheelins_simulate"), "--config",
           os.path.join(d, "simulation.yaml"), "--output", sim, "--seed", str(seed)] + list(sim_flags)
    if args.short:
        cmd += ["--duration", str(duration)]
    subprocess.run(cmd, check=True, capture_output=True)
    true_cfg = os.path.join(sim, "wheel_imu.yaml")
    wrong = os.path.join(sim, "wrong.yaml")
    wrong_config(true_cfg, wrong)
    if args.calibration:  # the calibration: section (docs/config.md)
        open(wrong, "a").write("\ncalibration:\n" + "".join(
            "  %s: %s\n" % tuple(kv.split("=")) for kv in args.calibration.split(",")))
    t0 = time.time()
    subprocess.run([os.path.join(args.build, "apps", "wheelins_calibrate"), "--config", wrong,
                    "--reference", os.path.join(sim, "truth.txt"), "--output",
                    os.path.join(d, "cal")], check=True, capture_output=True)
    seconds = time.time() - t0
    cal = json.load(open(os.path.join(d, "cal", "calibration.json")))
    truth = truth_installation(true_cfg)
    row = {"case": case, "seconds": seconds, "unobservable": cal["unobservable"],
           "weakly_determined": cal["weakly_determined"], "z": {}, "z_white": {},
           "err": {}, "std": {}, "hac_bandwidth_s": cal.get("hac_bandwidth_s"),
           "residuals": cal.get("residuals")}
    names = cal["parameters"]
    for i, name in enumerate(names[:6]):
        if name.startswith("lever_arm_m"):
            k = int(name[-2])
            est, std, tru = cal["lever_arm_m"][k], cal["lever_arm_m_std"][k], truth["lever_arm_m"][k]
        else:
            est, std, tru = cal[name], cal[name + "_std"], truth[name]
        e = est - tru
        row["err"][name] = e
        row["std"][name] = std
        if name == "radius_m":
            row["radius_m"] = tru
        row["z"][name] = e / std
        row["z_white"][name] = e / cal["std_white"][i]
    if not args.no_ekf:
        row["ekf"] = {name: ekf_scores(args.build, cfg, os.path.join(d, "ekf_" + name)) for name, cfg in
                      [("true", true_cfg), ("cal", os.path.join(d, "cal", "calibrated.yaml")), ("wrong", wrong)]}
        for name in ["true", "cal", "wrong"]:
            row["drift_" + name] = row["ekf"][name]["horizontal_final_pct"]
    if not args.keep:
        for sub in ["sim", "ekf_true", "ekf_cal", "ekf_wrong"]:
            shutil.rmtree(os.path.join(d, sub), ignore_errors=True)
    print(json.dumps(row), flush=True)
    return row


def weak(r, n):
    """The tool's weakly_determined (calibration.weak_*_std defaults), recomputed
    from the std for results written before the tool reported it."""
    if "weakly_determined" in r:
        return n in r["weakly_determined"]
    limit = 0.001 if n.startswith("lever") else (0.1 if n.startswith("mount") else 0.00033 * r.get("radius_m", 0.1))
    return r["std"][n] > limit


def summary(rows, with_ekf):
    zs, zw, listed_err = {}, {}, {}
    for r in rows:
        for n in r["z"]:
            if n not in r["unobservable"] and not weak(r, n):
                listed_err.setdefault(n, []).append(abs(r["err"][n]))
    for r in rows:
        for n, z in r["z"].items():
            if n not in r["unobservable"]:
                zs.setdefault(n, []).append(z)
                zw.setdefault(n, []).append(r["z_white"][n])
    print("| parameter | max abs error | max abs error, not listed weak (n) | RMS error/sigma | "
          "max abs error/sigma | RMS error/sigma_white | n |")
    print("|---|---|---|---|---|---|---|")
    rms = lambda v: math.sqrt(sum(x * x for x in v) / len(v))
    for n, z in zs.items():
        errs = [abs(r["err"][n]) for r in rows if n not in r["unobservable"]]
        le = listed_err.get(n, [])
        print("| %s | %.4g | %s | %.2f | %.2f | %.2f | %d |" % (
            n, max(errs), ("%.4g (%d)" % (max(le), len(le))) if le else "- (0)", rms(z), max(abs(x) for x in z),
            rms(zw[n]), len(z)))
    print("| case | calib time [s] | HAC bandwidth [s] | unobservable; weakly determined | lever arm error [mm] (std) |"
          + (" EKF final drift true / calibrated / wrong [%] |" if with_ekf else ""))
    print("|---|---|---|---|---|" + ("---|" if with_ekf else ""))
    for r in rows:
        lever = ", ".join("%.1f (%.1f)" % (1e3 * r["err"]["lever_arm_m[%d]" % k], 1e3 * r["std"]["lever_arm_m[%d]" % k])
                          for k in range(3))
        line = "| %s | %.1f | %.1f | %s; %s | %s |" % (r["case"], r["seconds"], r["hac_bandwidth_s"] or 0,
                                                     ", ".join(r["unobservable"]),
                                                     ", ".join(n for n in r["z"] if weak(r, n)), lever)
        if with_ekf:
            line += " %.3f / %.3f / %.3f |" % (r["drift_true"], r["drift_cal"], r["drift_wrong"])
        print(line)


def ekf_summary(rows):
    """The --ekf_only tables: the EKF with the true and the calibrated
    installation (and the spread over --sensitivity draws), the calibrated
    mount against the gyro's apparent spin axis."""
    sens = "perturbed_drift_mean_pct" in rows[0]
    print("| case | EKF true / calibrated: final [%] | horizontal RMS [m] | drift mean [%] |"
          + (" drift mean, true installation moved by sigma/2: mean (sd) [min, max] [%] |" if sens else ""))
    print("|---|---|---|---|" + ("---|" if sens else ""))
    for r in rows:
        t, c = r["ekf"]["true"], r["ekf"]["cal"]
        line = "| %s | %.3f / %.3f | %.2f / %.2f (%+.0f %%) | %.3f / %.3f (%+.0f %%) |" % (
            r["case"], t["horizontal_final_pct"], c["horizontal_final_pct"], t["horizontal_rms_m"],
            c["horizontal_rms_m"], 100 * (c["horizontal_rms_m"] / t["horizontal_rms_m"] - 1),
            t["drift_mean_pct"], c["drift_mean_pct"], 100 * (c["drift_mean_pct"] / t["drift_mean_pct"] - 1))
        if sens:
            v = r["perturbed_drift_mean_pct"]
            mean = sum(v) / len(v)
            sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (len(v) - 1))
            line += " %.3f (%.3f, %.0f %%) [%.3f, %.3f] |" % (mean, sd, 100 * sd / mean, min(v), max(v))
        print(line)
    tot = lambda k: sum(r["ekf"][k]["drift_mean_pct"] for r in rows)
    print("sum of the drift means: true %.3f, calibrated %.3f (%+.0f %%)" % (
        tot("true"), tot("cal"), 100 * (tot("cal") / tot("true") - 1)))
    if "mount_err" in rows[0]:
        print("| case | mount error pitch / heading [deg] | gyro's apparent axis - truth [deg] | error - apparent [deg] |")
        print("|---|---|---|---|")
        for r in rows:
            e, a = r["mount_err"], r["apparent_err"]
            print("| %s | %+.4f / %+.4f | %+.4f / %+.4f | %+.4f / %+.4f |" % (
                r["case"], e[0], e[1], a[0], a[1], e[0] - a[0], e[1] - a[1]))


WID_IMUS = ["IMU3", "IMU4", "IMU3_radial", "IMU4_radial"]


def wid_importer_estimates(summary):
    text = open(summary).read()
    m = re.search(r"mount angles\s+pitch (\S+) deg, heading (\S+) deg", text)
    lever = re.search(r"lever arm\s+l_b = \[([^\]]*)\]", text)
    radius = re.search(r"radius\s+implied (\S+) m", text)
    return {"mount": [float(m.group(1)), float(m.group(2))],
            "lever": [float(x) for x in lever.group(1).split()] if lever else None,
            "radius": float(radius.group(1))}


def run_wid(args):
    print("| trial / IMU | mount pitch / heading [deg]: calibrated (std) | spin-axis estimate | "
          "lever arm [m]: calibrated (std) | centripetal fit | radius [m]: calibrated (std) | "
          "implied by the GNSS distance | unobservable | time [s] |")
    print("|---|---|---|---|---|---|---|---|---|")
    rows = []
    for trial in args.wid.split(","):
        for imu in WID_IMUS:
            d = os.path.join(args.out, "wid", "%s_%s" % (trial, imu))
            subprocess.run([os.path.join(args.build, "apps", "wheelins_import_wid"), "--trial",
                            os.path.join(args.wid_dir, trial), "--imu", imu, "--output", d,
                            "--gnss_section=false"],  # self-calibration: no GNSS in the run config
                           check=True, capture_output=True)
            imp = wid_importer_estimates(os.path.join(d, "import_summary.txt"))
            t0 = time.time()
            subprocess.run([os.path.join(args.build, "apps", "wheelins_calibrate"), "--config",
                            os.path.join(d, "config.yaml"), "--output", os.path.join(d, "cal")],
                           check=True, capture_output=True)
            seconds = time.time() - t0
            cal = json.load(open(os.path.join(d, "cal", "calibration.json")))
            guess = cal["guess"]["lever_arm_m"]
            vec = lambda v: "[" + ", ".join("%.4f" % x for x in v) + "]"
            print("| %s %s | %.3f / %.3f (%.2f / %.2f) | %.3f / %.3f | %s (%s) | %s | %.4f (%.4f) | %.4f | %s | %.1f |" % (
                trial, imu, cal["mount_pitch_deg"], cal["mount_heading_deg"], cal["mount_pitch_deg_std"],
                cal["mount_heading_deg_std"], imp["mount"][0], imp["mount"][1], vec(cal["lever_arm_m"]),
                vec(cal["lever_arm_m_std"]), vec(guess), cal["radius_m"], cal["radius_m_std"], imp["radius"],
                ", ".join(cal["unobservable"]), seconds), flush=True)
            rows.append({"trial": trial, "imu": imu, "importer": imp, "calibration": cal})
            os.remove(os.path.join(d, "imu.bin"))
    json.dump(rows, open(os.path.join(args.out, "results_wid.json"), "w"), indent=1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "rel"))
    ap.add_argument("--out", default="/tmp/calib2/exp")
    ap.add_argument("--routes", default="robot-track1,car-track3")
    ap.add_argument("--short", action="store_true", help="the shortened runs (duration of CASES)")
    ap.add_argument("--no_ekf", action="store_true")
    ap.add_argument("--keep", action="store_true")
    ap.add_argument("--ablation", action="store_true")
    ap.add_argument("--calibration", default="", help="calibration: keys, e.g. hac_bandwidth=30")
    ap.add_argument("--ablation_case", default="car-track3:3")
    ap.add_argument("--variants", default="", help="ablation variants to run (default: all)")
    ap.add_argument("--ekf_only", action="store_true",
                    help="simulate again and run the EKF with the true config and OUT/<case>/cal/calibrated.yaml")
    ap.add_argument("--sensitivity", type=int, default=0,
                    help="with --ekf_only: EKF runs with the true installation moved by half the calibrated std")
    ap.add_argument("--summary", default="", help="print the tables of a results*.json again")
    ap.add_argument("--wid", default="", help="WID trials, e.g. trial02,trial04,trial08")
    ap.add_argument("--wid_dir", default="/work/shared/data/wid")
    args = ap.parse_args()
    if args.wid:
        run_wid(args)
        return
    if args.summary:
        rows = json.load(open(args.summary))
        if "perturbed_drift_mean_pct" in rows[0] or "mount_err" in rows[0]:
            ekf_summary(rows)
        else:
            summary(rows, "drift_true" in rows[0])
        return
    rows = []
    if args.ablation:
        route, seed = args.ablation_case.split(":")
        case = [c for c in CASES if c[0] == route and c[2] == int(seed)][0]
        for name, edits, flags in ABLATION:
            if args.variants and name not in args.variants.split(","):
                continue
            rows.append(run_case(args, "%s-s%s-%s" % (route, seed, name), *case, edits=edits, sim_flags=flags))
    else:
        routes = args.routes.split(",")
        for c in CASES:
            if c[0] in routes:
                rows.append((ekf_only if args.ekf_only else run_case)(args, "%s-s%d" % (c[0], c[2]), *c))
    if args.ekf_only:
        json.dump(rows, open(os.path.join(args.out, "results_ekf.json"), "w"), indent=1)
        ekf_summary(rows)
        return
    os.makedirs(args.out, exist_ok=True)
    json.dump(rows, open(os.path.join(args.out, "results%s.json" % ("_ablation" if args.ablation else "")), "w"),
              indent=1)
    summary(rows, not args.no_ekf)


if __name__ == "__main__":
    main()
