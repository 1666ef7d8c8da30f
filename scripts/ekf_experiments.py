#!/usr/bin/python3
"""The EKF's end-to-end experiments of issue 4, one command (docs/ekf.md).

    /usr/bin/python3 scripts/ekf_experiments.py [--build build/release]
        [--out /tmp/wheelins_ekf_experiments] [--only paper,mounting,gyrobias,nees]

Needs the generated datasets (scripts/generate_datasets.sh) and the programs
wheelins_run and wheelins_simulate in BUILD/apps. Every run is
`wheelins_run --config VARIANT --estimator ekf --output DIR` on a variant of
a generated config written into OUT (paths made absolute, a few keys
changed, an `ekf:` section added); the figures are read from DIR/scores.json
(evaluation/score.h: the paper's drift rate with l = 100 m, vehicle heading
RMS / MAX) and DIR/std.txt. Results: printed and written to OUT/results.md.

Experiments:
  paper     robot-track1 and car-track3, Wheel-INS (Wheel-IMU) and ODO/INS
            (body IMU + odometer), with the Earth rotation the simulated gyros
            sense modelled (mechanization.earth_rotation: true; the generated
            configs say false, as the original program).
  mounting  robot-track1 with its mounting angles (heading -4.5 deg, pitch
            2.5 deg) compensated from the config, the same route simulated
            with zero mounting angles, and the angles left uncompensated.
  gyrobias  paper Fig. 6 on robot-track1 simulated without its inserted
            stops (Test 1 drove without stopping): initial gyro bias from
            the static period; none ("no initbg", estimators started at the
            onset of motion with the reference's attitude); none + 10x and 50x the Earth rate
            (15.041 deg/h) added to each raw gyro axis; Wheel-INS vs ODO/INS;
            without stationary updates, as the paper's programs
            (--gyrobias_zihr: with them).
  nees      20 Monte-Carlo runs of the smoke route (seeds 1..20, same
            motion, new sensor errors and noise): average NEES of position
            (3 dof) and vehicle heading (1 dof) against the 95 % chi-square
            band, using the diagonal of P written in std.txt (the ctest
            EkfNees.MonteCarloAverageInsideChiSquareBand, tests/test_ekf_nees.cc,
            does the same in memory with the full position block of P).
"""
import argparse
import json
import os
import re
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EARTH_RATE_DEG_H = 15.041067  # deg/h
# 95 % two-sided chi-square quantiles (standard tables) for N = 20 runs:
# chi2(60) and chi2(20) at 0.025 / 0.975, divided by N.
NEES_RUNS = 20
BAND_POS = (40.482 / NEES_RUNS, 83.298 / NEES_RUNS)   # 3 dof x 20 runs
BAND_HEAD = (9.591 / NEES_RUNS, 34.170 / NEES_RUNS)   # 1 dof x 20 runs


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.stderr.write(r.stdout + r.stderr)
        raise SystemExit("failed: " + " ".join(cmd))
    return r.stdout


def variant(src_yaml, dst_yaml, replace=None, ekf=None):
    """Copies a generated config with absolute paths, replaced keys and an ekf section."""
    base = os.path.dirname(os.path.abspath(src_yaml))
    out = []
    for line in open(src_yaml):
        m = re.match(r"^(\s*path:\s*)(\S+)(.*)$", line)
        if m and not os.path.isabs(m.group(2)):
            line = m.group(1) + os.path.join(base, m.group(2)) + m.group(3) + "\n"
        for key, value in (replace or {}).items():
            m = re.match(r"^(\s*%s:\s*)([^#\n]*)(.*)$" % re.escape(key), line)
            if m:
                line = m.group(1) + str(value) + "\n"
        out.append(line)
    if ekf:
        out.append("ekf:\n")
        for key, value in ekf.items():
            out.append("  %s: %s\n" % (key, value))
    os.makedirs(os.path.dirname(dst_yaml), exist_ok=True)
    with open(dst_yaml, "w") as f:
        f.writelines(out)
    return dst_yaml


def ekf_run(app, config, out_dir):
    run([app, "--config", config, "--estimator", "ekf", "--output", out_dir])
    with open(os.path.join(out_dir, "scores.json")) as f:
        return json.load(f)


def fmt(x, d=3):
    return "n/a" if x is None else ("%.*f" % (d, x))


def paper(args, app, lines):
    lines.append("## Drift rate and heading (paper Table III protocol)\n")
    lines.append("| dataset | system | drift MEAN % | drift STD % | heading RMS deg | heading MAX deg | paper Wheel-INS MEAN % / RMS deg |")
    lines.append("|---|---|---|---|---|---|---|")
    targets = {"robot-track1": "0.59 / 1.93 (Test 1)", "car-track3": "0.62 / 0.96 (Test 5)"}
    for name in ("robot-track1", "car-track3"):
        d = os.path.join(ROOT, "data", "generated", name)
        for system, cfg in (("Wheel-INS", "wheel_imu.yaml"), ("ODO/INS", "body_imu.yaml")):
            v = variant(os.path.join(d, cfg), os.path.join(args.out, "paper", name, cfg),
                        {"earth_rotation": "true"})
            s = ekf_run(app, v, os.path.join(args.out, "paper", name, system.replace("/", "_")))
            lines.append("| %s | %s | %s | %s | %s | %s | %s |" % (
                name, system, fmt(s["drift_mean_pct"]), fmt(s["drift_std_pct"]),
                fmt(s["heading_rms_deg"]), fmt(s["heading_max_deg"]),
                targets[name] if system == "Wheel-INS" else ""))
    lines.append("")


def simulate_variant(args, name, replace, tag):
    """Simulates data/<name>/simulation.yaml with replaced keys into OUT/sim/<tag>."""
    src = os.path.join(ROOT, "data", name, "simulation.yaml")
    base = os.path.dirname(src)
    out = []
    open_list = False  # inside a replaced flow list that spans lines
    for line in open(src):
        if open_list:
            open_list = "]" not in line.split("#")[0]
            continue
        m = re.match(r"^(\s*(?:kml|record):\s*)(\S+)(.*)$", line)
        if m and not os.path.isabs(m.group(2)):
            line = m.group(1) + os.path.normpath(os.path.join(base, m.group(2))) + m.group(3) + "\n"
        for key, value in replace.items():
            m = re.match(r"^(\s*%s:\s*)([^#\n]*)(.*)$" % re.escape(key), line)
            if m:
                open_list = "[" in m.group(2) and "]" not in m.group(2)
                line = m.group(1) + str(value) + "\n"
        out.append(line)
    cfg = os.path.join(args.out, "sim", tag + ".yaml")
    os.makedirs(os.path.dirname(cfg), exist_ok=True)
    with open(cfg, "w") as f:
        f.writelines(out)
    data = os.path.join(args.out, "sim", tag)
    return cfg, data


def mounting(args, app, sim, lines):
    """Drift with mounting angles (compensated / not) against zero angles, averaged over seeds."""
    lines.append("## Mounting angles (robot-track1, heading -4.5 deg, pitch 2.5 deg), mean over %d seeds\n" % args.mount_seeds)
    res = {"zero": [], "comp": [], "noncomp": []}
    for seed in range(1, args.mount_seeds + 1):
        for tag, sim_replace in (("zero", {"mount_pitch": 0, "mount_heading": 0}), ("comp", {})):
            cfg, data = simulate_variant(args, "robot-track1", sim_replace, "robot-%s" % tag)
            data = os.path.join(args.out, "mount", "%s_seed%d" % (tag, seed))
            run([sim, "--config", cfg, "--output", data, "--seed", str(seed)])
            v = variant(os.path.join(data, "wheel_imu.yaml"), os.path.join(data, "run.yaml"),
                        {"earth_rotation": "true"})
            res[tag].append(ekf_run(app, v, os.path.join(data, "ekf")))
            if tag == "comp":
                v = variant(os.path.join(data, "wheel_imu.yaml"), os.path.join(data, "run_noncomp.yaml"),
                            {"earth_rotation": "true", "mount_pitch": 0, "mount_heading": 0})
                res["noncomp"].append(ekf_run(app, v, os.path.join(data, "ekf_noncomp")))
    lines.append("| case | drift MEAN % (per seed) | mean | heading RMS deg (mean) |")
    lines.append("|---|---|---|---|")
    mean = {}
    for tag, label in (("zero", "simulated without mounting angles"),
                       ("comp", "mounting angles, compensated from the config"),
                       ("noncomp", "mounting angles, not compensated (config 0)")):
        d = [r["drift_mean_pct"] for r in res[tag]]
        h = [r["heading_rms_deg"] for r in res[tag]]
        mean[tag] = float(np.mean(d))
        lines.append("| %s | %s | %.3f | %.3f |" % (label, ", ".join("%.3f" % x for x in d), mean[tag], float(np.mean(h))))
    lines.append("\nCost of compensated mounting angles in drift (mean over seeds): %+.1f %% (target < 10 %%).\n"
                 % (100 * (mean["comp"] / mean["zero"] - 1)))


def motion_start_state(truth_path):
    """Time, IMU position and IMU attitude [deg] of the last truth record before
    the vehicle moves (truth columns: docs/formats.md)."""
    truth = load(truth_path)
    moving = np.nonzero(truth[:, 16] > 1e-3)[0]
    k = max(int(moving[0]) - 1, 0) if len(moving) else 0
    return truth[k, 0], truth[k, 13:16], truth[k, 10:13]


def gyrobias(args, app, sim, lines):
    """Paper Fig. 6: Test 1, the robot driving without stops; the initial
    heading and position given by the reference. Case 1 takes the initial gyro
    bias from the static period at the start; the 'no initbg' cases start the
    estimators at the onset of motion with the reference's attitude and no
    bias estimate, then add 10x and 50x the Earth rate to the raw gyros."""
    lines.append("## Gyro-bias experiment (paper Fig. 6, robot-track1 without inserted stops%s)\n"
                 % (", ZUPT/ZIHR on" if args.gyrobias_zihr else ", no ZUPT/ZIHR as in the paper"))
    lines.append("| case | Wheel-INS drift MEAN % | Wheel-INS heading RMS deg | ODO/INS drift MEAN % | ODO/INS heading RMS deg |")
    lines.append("|---|---|---|---|---|")
    cfg_sim, d = simulate_variant(args, "robot-track1", {"stops": "[]"}, "robot-nostops")
    run([sim, "--config", cfg_sim, "--output", d])
    no_initbg = {"init_gyro_bias": "false"}
    cases = [("initial gyro bias from the static period", {}, False),
             ("no initbg", no_initbg, True),
             ("no initbg + 10e", dict(no_initbg, raw_gyro_offset="[%g, %g, %g]" % ((10 * EARTH_RATE_DEG_H,) * 3)), True),
             ("no initbg + 50e", dict(no_initbg, raw_gyro_offset="[%g, %g, %g]" % ((50 * EARTH_RATE_DEG_H,) * 3)), True)]
    # As in the paper's programs (and the original Wheel-INS): no stationary
    # updates. A ZIHR observes the vertical gyro bias in the static start and
    # stops and would hide the effect (--gyrobias_zihr keeps the defaults).
    if not args.gyrobias_zihr:
        cases = [(label, dict(ekf, stationary="{zupt: false, zihr: false}"), at_motion)
                 for label, ekf, at_motion in cases]
    for i, (label, ekf, at_motion) in enumerate(cases):
        res = []
        for cfg, truth in (("wheel_imu.yaml", "truth.txt"), ("body_imu.yaml", "body_truth.txt")):
            replace = {"earth_rotation": "true"}
            if at_motion:
                t0, p0, rpy0 = motion_start_state(os.path.join(d, truth))
                replace.update({"start_time": "%.6f" % t0, "static_duration": "0",
                                "position": "[%.9f, %.9f, %.9f]" % tuple(p0),
                                "attitude_rpy": "[%.9f, %.9f, %.9f]" % tuple(rpy0)})
            v = variant(os.path.join(d, cfg), os.path.join(args.out, "gyrobias", "%d_%s" % (i, cfg)),
                        replace, ekf)
            res.append(ekf_run(app, v, os.path.join(args.out, "gyrobias", "%d_%s" % (i, cfg[:-5]))))
        lines.append("| %s | %s | %s | %s | %s |" % (label, fmt(res[0]["drift_mean_pct"]), fmt(res[0]["heading_rms_deg"]),
                                                    fmt(res[1]["drift_mean_pct"]), fmt(res[1]["heading_rms_deg"])))
    lines.append("")


def load(path):
    return np.loadtxt(path, comments="#")


def nees_ctest(args, lines):
    """The authoritative NEES figure: the ctest EkfNees (tests/test_ekf_nees.cc:
    full position covariance, initial errors drawn from P0, band from
    ekf/chi_square.h)."""
    exe = os.path.join(args.build, "tests", "test_ekf_nees")
    out = subprocess.run([exe, "--gtest_filter=EkfNees.MonteCarloAverageInsideChiSquareBand"],
                         capture_output=True, text=True, check=True).stdout
    lines.append("## NEES over 20 Monte-Carlo runs (smoke route, ctest EkfNees)\n")
    lines.extend(l for l in out.splitlines() if l.startswith("NEES"))
    lines.append("")


def nees(args, app, sim, lines):
    """Older script variant (diagonal of P from std.txt, exact start): kept as
    --only nees_script for comparison; the ctest is the reference."""
    lines.append("## NEES over %d Monte-Carlo runs (smoke route)\n" % NEES_RUNS)
    pos_sum = None
    head_sum = None
    for seed in range(1, NEES_RUNS + 1):
        cfg, data = simulate_variant(args, "smoke", {}, "smoke")
        data = os.path.join(args.out, "mc", "seed%02d" % seed)
        run([sim, "--config", cfg, "--output", data, "--seed", str(seed)])
        replace = {"earth_rotation": "true"}
        replace.update(args.nees_set)
        v = variant(os.path.join(data, "wheel_imu.yaml"), os.path.join(data, "run.yaml"), replace,
                    args.nees_ekf)
        out = os.path.join(data, "ekf")
        ekf_run(app, v, out)
        traj = load(os.path.join(out, "traj.txt"))
        std = load(os.path.join(out, "std.txt"))
        veh = load(os.path.join(out, "vehicle.txt"))
        truth = load(os.path.join(data, "truth.txt"))
        k = np.searchsorted(traj[:, 0], truth[:, 0] - 1e-6)
        ok = (k < len(traj)) & (np.abs(traj[np.minimum(k, len(traj) - 1), 0] - truth[:, 0]) < 1e-6)
        k, tr = k[ok], truth[ok]
        e_pos = traj[k, 1:4] - tr[:, 13:16]
        pos = np.sum((e_pos / std[k, 1:4]) ** 2, axis=1)
        dpsi = (veh[k, 9] - tr[:, 9] + 180.0) % 360.0 - 180.0
        head = (dpsi / std[k, 9]) ** 2
        skip = std[k, 1] <= 0  # none expected
        pos[skip] = np.nan
        if pos_sum is None:
            pos_sum, head_sum, times = pos, head, tr[:, 0] - tr[0, 0]
        n = min(len(pos_sum), len(pos))
        pos_sum, head_sum, times = pos_sum[:n] + pos[:n], head_sum[:n] + head[:n], times[:n]
    pos_avg = pos_sum / NEES_RUNS
    head_avg = head_sum / NEES_RUNS
    moving = times > 1.0  # after the first second (P0 set from the config)
    lines.append("| quantity | time-average of the MC-average NEES | 95 % band (per epoch) | epochs inside the band |")
    lines.append("|---|---|---|---|")
    for label, avg, band, dof in (("position (3 dof)", pos_avg, BAND_POS, 3),
                                  ("vehicle heading (1 dof)", head_avg, BAND_HEAD, 1)):
        a = avg[moving]
        inside = np.mean((a >= band[0]) & (a <= band[1]))
        lines.append("| %s | %.2f (expected %d) | [%.2f, %.2f] | %.0f %% |" % (label, np.nanmean(a), dof, band[0], band[1], 100 * inside))
    lines.append("")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    p.add_argument("--out", default="/tmp/wheelins_ekf_experiments")
    p.add_argument("--only", default="paper,mounting,gyrobias,nees")
    p.add_argument("--nees_set", action="append", default=[],
                   help="KEY=VALUE replaced in the NEES runs' configs (e.g. wheel_speed_std=[0.035,0.02,0.1])")
    p.add_argument("--nees_ekf", action="append", default=[],
                   help="KEY=VALUE added to the ekf: section of the NEES runs (e.g. stationary={zihr: false}, road_slope_std=0)")
    p.add_argument("--gyrobias_zihr", action="store_true",
                   help="keep the stationary updates (ZUPT/ZIHR) in the gyro-bias experiment")
    p.add_argument("--mount_seeds", type=int, default=5, help="seeds averaged in the mounting experiment")
    args = p.parse_args()
    args.nees_set = dict(kv.split("=", 1) for kv in args.nees_set)
    args.nees_ekf = dict(kv.split("=", 1) for kv in args.nees_ekf)
    app = os.path.join(args.build, "apps", "wheelins_run")
    sim = os.path.join(args.build, "apps", "wheelins_simulate")
    for exe in (app, sim):
        if not os.path.exists(exe):
            raise SystemExit("missing %s: build it (cmake --build %s --target %s)" % (exe, args.build, os.path.basename(exe)))
    for name in ("robot-track1", "car-track3"):
        if not os.path.exists(os.path.join(ROOT, "data", "generated", name, "wheel_imu.yaml")):
            raise SystemExit("dataset %s not generated: scripts/generate_datasets.sh %s" % (name, name))
    os.makedirs(args.out, exist_ok=True)
    lines = ["# EKF experiments (scripts/ekf_experiments.py)\n"]
    only = args.only.split(",")
    if "paper" in only:
        paper(args, app, lines)
    if "mounting" in only:
        mounting(args, app, sim, lines)
    if "gyrobias" in only:
        gyrobias(args, app, sim, lines)
    if "nees" in only:
        nees_ctest(args, lines)
    if "nees_script" in only:
        nees(args, app, sim, lines)
    text = "\n".join(lines) + "\n"
    print(text)
    with open(os.path.join(args.out, "results.md"), "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
