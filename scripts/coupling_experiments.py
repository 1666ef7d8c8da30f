#!/usr/bin/python3
"""Car-route heading with and without the EKF's gyro axle-coupling states
(issue 12 item 7; docs/ekf.md, "Gyro axle coupling"), one command:

    /usr/bin/python3 scripts/coupling_experiments.py --build build/release \\
        [--out /tmp/wheelins_coupling] [--seeds 1 2 3 4 5] \\
        [--strong 6:-0.15,0.10 7:0.20,-0.10 8:0.10,0.20] [--jobs 2]

For every seed, data/car-track3/simulation.yaml is simulated with
`wheelins_simulate --seed N` (every MEMS error on: the class draws the gyro
non-orthogonality N with std 0.05 deg). A `--strong SEED:A,B` case gives the
gyro N explicitly (wheel_imu.gyro_nonorthogonality, docs/datasets.md): the
spin-axis column N(y,x) = A, N(z,x) = B deg (car-track3's axle is IMU x),
the other four elements +-0.05 deg. Each dataset is run with
`wheelins_run --estimator ekf` on its generated wheel_imu.yaml (true
installation and noise, Earth rotation on as in the data) twice:
`ekf.estimate_gyro_axle_coupling` true and false. The project's own
noise-free run (`wheelins_simulate --no_errors`, the same motion) is the
reference. Figures from each run's scores.json (the paper's drift MEAN,
vehicle heading RMS) and the coupling estimate from summary.txt; the
true N column from sensor_truth.yaml. Results: printed and written to
OUT/results.md. Runs already done (scores.json present) are not redone.
"""
import argparse
import concurrent.futures
import json
import os
import re
import subprocess
import sys

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from ekf_experiments import ROOT, run, variant  # noqa: E402

DEFINITION = os.path.join(ROOT, "data", "car-track3", "simulation.yaml")
OTHER_ELEMENTS_DEG = 0.05  # |N| of the four elements off the spin column in a --strong case


def definition(out, tag, spin_column, terms=None):
    """A copy of the car definition with absolute paths and, if given, the gyro N
    and the error terms ({"gyro_error_terms": ..., "accel_error_terms": ...})."""
    with open(DEFINITION) as f:
        d = yaml.safe_load(f)
    base = os.path.dirname(DEFINITION)
    d["route"]["kml"] = os.path.normpath(os.path.join(base, d["route"]["kml"]))
    d["speed"]["record"] = os.path.normpath(os.path.join(base, d["speed"]["record"]))
    if spin_column is not None:
        a, b, o = spin_column[0], spin_column[1], OTHER_ELEMENTS_DEG
        d["wheel_imu"]["gyro_nonorthogonality"] = [[0, o, -o], [a, 0, o], [b, -o, 0]]
    d["wheel_imu"].update(terms or {})
    path = os.path.join(out, "sim", tag + ".yaml")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        yaml.safe_dump(d, f)
    return path


def simulate(sim, cfg, data, seed=None, no_errors=False):
    if os.path.exists(os.path.join(data, "wheel_imu.yaml")):
        return
    cmd = ["nice", sim, "--config", cfg, "--output", data]
    if seed is not None:
        cmd += ["--seed", str(seed)]
    if no_errors:
        cmd.append("--no_errors")
    run(cmd)


def ekf(app, data, coupling):
    """(scores, summary text) of the EKF with the coupling states on / off."""
    tag = "on" if coupling else "off"
    cfg = variant(os.path.join(data, "wheel_imu.yaml"), os.path.join(data, "run_%s.yaml" % tag),
                  ekf={"estimate_gyro_axle_coupling": "true" if coupling else "false"})
    out = os.path.join(data, "ekf_" + tag)
    if not os.path.exists(os.path.join(out, "scores.json")):
        run(["nice", app, "--config", cfg, "--estimator", "ekf", "--output", out, "--progress", "off"])
    with open(os.path.join(out, "scores.json")) as f:
        scores = json.load(f)
    with open(os.path.join(out, "summary.txt")) as f:
        return scores, f.read()


def true_spin_column(data):
    """(N(y,x), N(z,x)) [deg] of the simulated Wheel-IMU gyro."""
    with open(os.path.join(data, "sensor_truth.yaml")) as f:
        t = yaml.safe_load(f)
    N = t["wheel_imu"]["gyro"]["nonorthogonality"]
    return N[1][0] * 57.29577951308232, N[2][0] * 57.29577951308232


def estimated(summary):
    m = re.search(r"N\(y,x\) = (\S+) deg.*N\(z,x\) = (\S+) deg", summary)
    return (float(m.group(1)), float(m.group(2))) if m else (float("nan"), float("nan"))


def case(app, sim, out, tag, seed, spin_column):
    data = os.path.join(out, tag)
    simulate(sim, definition(out, tag, spin_column), data, seed=seed)
    on, summary = ekf(app, data, True)
    off, _ = ekf(app, data, False)
    return tag, seed, true_spin_column(data), estimated(summary), on, off


# One MEMS error type at a time (--isolate): (tag, gyro terms, accel terms).
ISOLATED = [("none", "none", "none"), ("all", "all", "all")] + [
    ("gyro_" + t, t, "none") for t in ("bias_turn_on", "bias_drift", "scale_turn_on", "scale_drift",
                                       "nonorthogonality", "white_noise")] + [
    ("accel_" + t, "none", t) for t in ("bias_turn_on", "bias_drift", "scale_turn_on", "scale_drift",
                                        "nonorthogonality", "white_noise")]


def in_plane_scale(data, run_dir):
    """(estimated, true) mean of the two in-plane gyro scale factors at the end [ppm]:
    the heading error they cause is this mean times the net turn (docs/ekf.md)."""
    with open(os.path.join(data, "sensor_truth.yaml")) as f:
        truth = yaml.safe_load(f)["wheel_imu"]
    with open(os.path.join(data, "wheel_imu.yaml")) as f:
        axle = yaml.safe_load(f)["installation"]["C_w0_b"][0]  # x_w (the axle) in b
    across = [i for i in range(3) if abs(axle[i]) < 0.5]
    with open(os.path.join(run_dir, "imuerror.txt")) as f:
        last = [line for line in f if not line.startswith("#")][-1].split()
    sg = [float(x) for x in last[7:10]]  # t, bg x3, ba x3, sg x3 [ppm]
    return (sum(sg[i] for i in across) / 2, sum(truth["gyro"]["scale"][i] for i in across) / 2)


def isolate(app, sim, out, seeds, jobs):
    """Heading RMS and the in-plane gyro scale estimate with one error type at a time
    (the states off; the filter's tuning is the MEMS class's in every case)."""
    def one(c):
        (tag, gyro, accel), seed = c
        data = os.path.join(out, "isolate", "%s_seed%d" % (tag, seed))
        simulate(sim, definition(out, "%s_seed%d" % (tag, seed), None,
                                 {"gyro_error_terms": gyro, "accel_error_terms": accel}), data, seed=seed)
        off, _ = ekf(app, data, False)
        scale = in_plane_scale(data, os.path.join(data, "ekf_off"))
        # About 1 GB a case: keep only the figures (summary, scores, IMU errors).
        for folder in (data, os.path.join(data, "ekf_off")):
            for name in os.listdir(folder):
                if name.endswith(".bin") or name.startswith(("traj", "vehicle", "std", "truth", "body_truth")):
                    os.remove(os.path.join(folder, name))
        return tag, seed, off, scale
    cases = [(c, s) for s in seeds for c in ISOLATED]
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        results = list(pool.map(one, cases))
    lines = ["# Car route, one MEMS error type at a time (scripts/coupling_experiments.py --isolate), "
             "axle-coupling states off\n",
             "| errors | seed | heading RMS deg | drift MEAN % | in-plane gyro scale mean, estimated / true ppm |",
             "|---|---|---|---|---|"]
    for tag, seed, off, (est, true) in results:
        lines.append("| %s | %d | %.3f | %.3f | %.0f / %.0f |" % (
            tag, seed, off["heading_rms_deg"], off["drift_mean_pct"], est, true))
    path = os.path.join(out, "isolate.md")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines + ["", "(written to %s)" % path]))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default=os.path.join(ROOT, "build", "release"))
    p.add_argument("--out", default="/tmp/wheelins_coupling")
    p.add_argument("--seeds", nargs="*", type=int, default=[1, 2, 3, 4, 5])
    p.add_argument("--strong", nargs="*", default=["6:-0.15,0.10", "7:0.20,-0.10", "8:0.10,0.20"],
                   help="SEED:A,B  a run with N(y,x) = A, N(z,x) = B deg")
    p.add_argument("--jobs", type=int, default=2, help="runs at a time (nice)")
    p.add_argument("--isolate", action="store_true",
                   help="instead: one MEMS error type at a time for --seeds (OUT/isolate.md)")
    args = p.parse_args()
    app = os.path.join(args.build, "apps", "wheelins_run")
    sim = os.path.join(args.build, "apps", "wheelins_simulate")
    for exe in (app, sim):
        if not os.path.exists(exe):
            raise SystemExit("missing %s: build it (cmake --build %s --target %s)" % (exe, args.build, os.path.basename(exe)))
    os.makedirs(args.out, exist_ok=True)
    if args.isolate:
        isolate(app, sim, args.out, args.seeds, args.jobs)
        return

    nf = os.path.join(args.out, "noise_free")
    simulate(sim, definition(args.out, "noise_free", None), nf, no_errors=True)
    noise_free, _ = ekf(app, nf, True)
    noise_free_off, _ = ekf(app, nf, False)

    cases = [("seed%d" % s, s, None) for s in args.seeds]
    for spec in args.strong:
        seed, column = spec.split(":")
        a, b = (float(x) for x in column.split(","))
        cases.append(("strong%s" % seed, int(seed), (a, b)))
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(lambda c: case(app, sim, args.out, *c), cases))

    lines = ["# Car-route heading with and without the gyro axle-coupling states "
             "(scripts/coupling_experiments.py)\n",
             "Noise-free run (the same motion, `--no_errors`): heading RMS %.3f deg, drift MEAN %.3f %% "
             "(states on; off: %.3f deg, %.3f %%).\n" % (
                 noise_free["heading_rms_deg"], noise_free["drift_mean_pct"],
                 noise_free_off["heading_rms_deg"], noise_free_off["drift_mean_pct"]),
             "| case | seed | true N(y,x), N(z,x) deg | estimated deg | heading RMS deg, on / off | "
             "drift MEAN %, on / off |",
             "|---|---|---|---|---|---|"]
    for tag, seed, true, est, on, off in results:
        lines.append("| %s | %d | %.3f, %.3f | %.3f, %.3f | %.3f / %.3f | %.3f / %.3f |" % (
            tag, seed, true[0], true[1], est[0], est[1], on["heading_rms_deg"], off["heading_rms_deg"],
            on["drift_mean_pct"], off["drift_mean_pct"]))
    mean = lambda key, i: sum(r[i][key] for r in results) / len(results)  # noqa: E731
    lines.append("| mean | | | | %.3f / %.3f | %.3f / %.3f |" % (
        mean("heading_rms_deg", 4), mean("heading_rms_deg", 5), mean("drift_mean_pct", 4),
        mean("drift_mean_pct", 5)))
    path = os.path.join(args.out, "results.md")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines + ["", "(written to %s)" % path]))


if __name__ == "__main__":
    main()
