#!/usr/bin/python3
"""What drift rate the EKF's and the batch smoother's own covariances predict,
next to what they measure (docs/smoother.md, "Full-batch smoother",
"Accuracy": why the batch cannot reach 0.8 x the EKF's drift), one command
over the outputs of scripts/smoother_experiments.py:

    /usr/bin/python3 scripts/smoother_bound.py [--out /tmp/wheelins_smoother_experiments]
        [--build build/release] [--exact OUT/exact] [--seeds 5] [--first_seed 1]
        [--draws 2000] [--step_s 0.1] [--report OUT/bound.md]

For each OUT/sim/<route>_seed<K> (truth.txt, sensor_truth.yaml, ekf/ and
batch/ with vehicle.txt, std.txt, scores.json; --prune of
smoother_experiments.py keeps these) and for the noise-free runs EXACT/<route>/
<variant>/{ekf,batch} (made with --build: each route simulated once with
wheelins_simulate --no_errors, both estimators run with the MEMS noise keys
of the first seed's paper.yaml, EXACT_VARIANTS; both then linearise at the
truth, so their std's are the measurement model's information itself):

predicted drift  the paper's drift rate (evaluation/metrics.h PaperDriftRate,
    l = 100 m) r_k = max{e_i : d_i <= k l} / (k l), MEAN = 1/K sum r_k, with the
    horizontal error e_i replaced by what the estimator's std.txt says of it,
    s_i = sqrt(sigma_N,i^2 + sigma_E,i^2) (the RMS of the 2x2 covariance, exact
    without the N-E correlation, which std.txt does not hold):
    "rigid"  e_i = E|z| s_i, one error shape scaled along the route (E|z| =
             sqrt(pi)/2, isotropic 2-D Gaussian);
    "MC"     Monte Carlo of the metric over draws of a process with
             independent increments and the same marginals on each axis,
             e_N,i = W_N(cummax sigma_N^2), e_E,i = W_E(cummax sigma_E^2)
             (W standard Brownian motions, the same draws for both
             estimators).
    For either model the ratio batch / EKF depends only on the std curves.
consistency  at the batch's last node both estimators have the same data:
    the two std's there (position N, E and heading) should be equal.
heading floor  the true sensor errors (sensor_truth.yaml): the in-plane gyros
    (the two axes normal to the axle, here y and z; the vehicle yaw rate
    projects onto them as cos/sin of the wheel angle) sense the yaw rate with
    the mean scale factor sbar = (s_y + s_z)/2, so the heading error grows as
    sbar * (psi(t) - psi(t0)), which no wheel-speed/NHC/ZUPT/ZIHR measurement
    observes (the trajectory is rotated consistently); the position error it
    alone makes, e(t) = int (Rz(dpsi) - I) v_ref dt, and its drift rate are
    printed next to the measured ones.
The table is printed and written to OUT/bound.md.
"""
import argparse
import json
import math
import os
import re
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATASETS = ["robot-track1", "car-track3"]
INCREMENT_M = 100.0  # l of the paper's drift rate (scores.json drift_increment_m)
# Columns (0-based) of the files read here (estimation/outputs.h, docs/formats.md).
STD_T, STD_DR_N, STD_DR_E, STD_PHI_D = 0, 1, 2, 9
STD_SG = slice(16, 19)
VEH_T, VEH_X, VEH_Y, VEH_YAW = 0, 1, 2, 9
TRU_T, TRU_P_N, TRU_P_E, TRU_V_N, TRU_V_E, TRU_YAW, TRU_DIST = 0, 1, 2, 4, 5, 9, 16
AXLE_AXIS = 0  # x along the axle (conventions.h; these configs: C_w0_b = I)


def read_columns(path, step):
    """Every step-th data row of a whitespace table as a float array."""
    rows = []
    n = 0
    with open(path) as f:
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            if n % step == 0:
                rows.append(line)
            n += 1
    return np.array(" ".join(rows).split(), dtype=float).reshape(len(rows), -1)


def first_rows(path, n):
    """The first n data rows."""
    lines = []
    with open(path) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                lines.append(line)
                if len(lines) == n:
                    break
    return np.array(" ".join(lines).split(), dtype=float).reshape(len(lines), -1)


def last_rows(path, n):
    """The last n data rows (with their full time resolution)."""
    with open(path, "rb") as f:
        f.seek(0, 2)
        size = f.tell()
        f.seek(max(0, size - 4000 * n))
        lines = f.read().decode().splitlines()[1:]
    lines = [l for l in lines if l.strip() and not l.startswith("#")][-n:]
    return np.array(" ".join(lines).split(), dtype=float).reshape(len(lines), -1)


def drift_mean(e, d, increment=INCREMENT_M):
    """PaperDriftRate MEAN of errors e (..., N) at distances d (N,), non-decreasing."""
    K = int(math.floor(d[-1] / increment + 1e-9))
    running = np.maximum.accumulate(e, axis=-1)
    idx = np.searchsorted(d, np.arange(1, K + 1) * increment * (1 + 1e-9), side="right") - 1
    rates = running[..., idx] / (np.arange(1, K + 1) * increment)
    return rates.mean(axis=-1)


def wrap_deg(a):
    return (a + 180.0) % 360.0 - 180.0


def true_gyro_scale(path):
    """Wheel-IMU gyro scale factors [ppm] from sensor_truth.yaml."""
    text = open(path).read()
    wheel = text.split("body_imu:")[0]
    m = re.search(r"gyro:\s*\n\s*bias:.*\n\s*scale:\s*\[([^\]]+)\]", wheel)
    if not m:
        sys.exit("%s: no wheel_imu gyro scale" % path)
    return np.array([float(x) for x in m.group(1).split(",")])


def load_curves(est_dir, truth, step_s, with_estimate=True):
    """The std (and error) curves of one estimator's outputs, thinned to step_s."""
    t_ref, d_ref = truth[:, TRU_T], truth[:, TRU_DIST]
    std_path = os.path.join(est_dir, "std.txt")
    head = first_rows(std_path, 3)
    step = max(1, int(round(step_s / (head[-1, STD_T] - head[-2, STD_T]))))
    std = read_columns(std_path, step)
    t = std[:, STD_T]
    keep = (t >= t_ref[0]) & (t <= t_ref[-1])
    std, t = std[keep], t[keep]
    c = dict(t=t, d=np.maximum.accumulate(np.interp(t, t_ref, d_ref)),
             sN=std[:, STD_DR_N], sE=std[:, STD_DR_E], s_psi=std[:, STD_PHI_D])
    if with_estimate:
        veh = read_columns(os.path.join(est_dir, "vehicle.txt"), step)[keep]
        p_n = np.interp(t, t_ref, truth[:, TRU_P_N])
        p_e = np.interp(t, t_ref, truth[:, TRU_P_E])
        c["e"] = np.hypot(veh[:, VEH_X] - p_n, veh[:, VEH_Y] - p_e)
        c["dpsi"] = wrap_deg(veh[:, VEH_YAW] - np.interp(t, t_ref, truth[:, TRU_YAW]))
    return c


def predicted(curves, args, rng_seed):
    """Drift MEAN that each std curve predicts: 'rigid' and Monte Carlo."""
    out = {}
    ez = math.sqrt(math.pi) / 2.0
    for est, c in curves.items():
        out[est + "_rigid"] = ez * drift_mean(np.hypot(c["sN"], c["sE"]), c["d"])
    # Monte Carlo on a common grid (the EKF's epochs; the batch's std at them).
    ce = curves["ekf"]
    grid = np.arange(0, len(ce["t"]), max(1, int(round(args.mc_step_s / args.step_s))))
    t_g, d_g = ce["t"][grid], ce["d"][grid]
    rng = np.random.default_rng(rng_seed)
    sums = {est: 0.0 for est in curves}
    done = 0
    while done < args.draws:
        n = min(200, args.draws - done)
        zN = rng.standard_normal((n, len(grid)))
        zE = rng.standard_normal((n, len(grid)))
        for est, c in curves.items():
            var_n = np.maximum.accumulate(np.interp(t_g, c["t"], c["sN"]) ** 2)
            var_e = np.maximum.accumulate(np.interp(t_g, c["t"], c["sE"]) ** 2)
            eN = np.cumsum(zN * np.sqrt(np.diff(var_n, prepend=0.0)), axis=1)
            eE = np.cumsum(zE * np.sqrt(np.diff(var_e, prepend=0.0)), axis=1)
            sums[est] += drift_mean(np.hypot(eN, eE), d_g).sum()
        done += n
    for est in curves:
        out[est + "_mc"] = sums[est] / args.draws
    return out


def by_thirds(curves):
    """RMS of the std's (and errors) over each third of the distance."""
    ce, cb = curves["ekf"], curves["batch"]
    rms = lambda x: float(np.sqrt(np.mean(x ** 2)))
    out = []
    for k in range(3):
        lo, hi = k / 3.0 * ce["d"][-1], (k + 1) / 3.0 * ce["d"][-1]
        se = (ce["d"] >= lo) & (ce["d"] <= hi)
        sb = (cb["d"] >= lo) & (cb["d"] <= hi)
        th = dict(s_ekf=rms(np.hypot(ce["sN"], ce["sE"])[se]), s_batch=rms(np.hypot(cb["sN"], cb["sE"])[sb]),
                  psi_ekf=rms(ce["s_psi"][se]), psi_batch=rms(cb["s_psi"][sb]))
        if "e" in ce:
            th.update(e_ekf=rms(ce["e"][se]), e_batch=rms(cb["e"][sb]))
        out.append(th)
    return out


def ratio_above(curves):
    """Largest batch std / EKF std along the route (position, heading), at the EKF's epochs."""
    ce, cb = curves["ekf"], curves["batch"]
    s_b = np.interp(ce["t"], cb["t"], np.hypot(cb["sN"], cb["sE"]))
    p_b = np.interp(ce["t"], cb["t"], cb["s_psi"])
    return dict(pos=float(np.max(s_b / np.hypot(ce["sN"], ce["sE"]))), psi=float(np.max(p_b / ce["s_psi"])))


def last_node(run_dir):
    """Both estimators' std at the batch's last node (same data for both)."""
    tail_b = last_rows(os.path.join(run_dir, "batch", "std.txt"), 400)
    tail_e = last_rows(os.path.join(run_dir, "ekf", "std.txt"), 400)
    changed = np.nonzero(np.any(np.diff(tail_b[:, 1:], axis=0) != 0, axis=1))[0]
    t_node = tail_b[changed[-1] + 1, STD_T] if len(changed) else tail_b[0, STD_T]
    ib = np.argmin(abs(tail_b[:, STD_T] - t_node))
    ie = np.argmin(abs(tail_e[:, STD_T] - t_node))
    return dict(t=t_node,
                s_ekf=math.hypot(tail_e[ie, STD_DR_N], tail_e[ie, STD_DR_E]),
                s_batch=math.hypot(tail_b[ib, STD_DR_N], tail_b[ib, STD_DR_E]),
                psi_ekf=tail_e[ie, STD_PHI_D], psi_batch=tail_b[ib, STD_PHI_D],
                sg_ekf=tail_e[ie, STD_SG], sg_batch=tail_b[ib, STD_SG])


def analyse(run_dir, args, rng_seed):
    truth = read_columns(os.path.join(run_dir, "truth.txt"), 1)
    t_ref = truth[:, TRU_T]
    curves = {est: load_curves(os.path.join(run_dir, est), truth, args.step_s) for est in ("ekf", "batch")}
    res = {}
    for est, c in curves.items():
        scores = json.load(open(os.path.join(run_dir, est, "scores.json")))
        res[est + "_measured"] = scores["drift_mean_pct"] / 100.0
        res[est + "_recomputed"] = drift_mean(c["e"], c["d"])
    res.update(predicted(curves, args, rng_seed))
    res["thirds"] = by_thirds(curves)
    res["above"] = ratio_above(curves)
    res["last_node"] = last_node(run_dir)
    # Heading floor from the true in-plane gyro scale.
    scale = true_gyro_scale(os.path.join(run_dir, "sensor_truth.yaml")) * 1e-6
    sbar = scale[[a for a in range(3) if a != AXLE_AXIS]].mean()
    yaw = np.radians(truth[:, TRU_YAW])
    dpsi = sbar * (yaw - yaw[0])
    dt = np.diff(t_ref, prepend=t_ref[0])
    vN, vE = truth[:, TRU_V_N], truth[:, TRU_V_E]
    # (Rz(dpsi) - I) v for a rotation about down (NED: N, E -> cos, sin).
    fN = (np.cos(dpsi) - 1) * vN - np.sin(dpsi) * vE
    fE = np.sin(dpsi) * vN + (np.cos(dpsi) - 1) * vE
    floor_e = np.hypot(np.cumsum(fN * dt), np.cumsum(fE * dt))
    res["sbar_ppm"] = sbar * 1e6
    res["net_yaw_deg"] = math.degrees(yaw[-1] - yaw[0])
    res["floor_dpsi_end_deg"] = math.degrees(dpsi[-1])
    res["floor_drift"] = drift_mean(floor_e, np.maximum.accumulate(truth[:, TRU_DIST]))
    ce, cb = curves["ekf"], curves["batch"]
    for est, c in curves.items():
        res[est + "_dpsi_end_deg"] = c["dpsi"][-1]
    dpsi_b = np.interp(ce["t"], cb["t"], cb["dpsi"])
    dpsi_floor = np.degrees(np.interp(ce["t"], t_ref, dpsi))
    res["heading_corr"] = float(np.corrcoef(ce["dpsi"], dpsi_b)[0, 1])
    res["heading_floor_corr_ekf"] = float(np.corrcoef(ce["dpsi"], dpsi_floor)[0, 1])
    res["heading_floor_corr_batch"] = float(np.corrcoef(dpsi_b, dpsi_floor)[0, 1])
    return res


# Noise-free data, the MEMS noise model: both estimators linearise at
# (almost) the truth, so their std's are the shared model's information
# itself, free of either estimator's linearisation errors.
EXACT_VARIANTS = [("mems", {}), ("gyro_scale_known", {"gs_std": "1"}),
                  ("gyro_scale_known_speed_std_0.0035", {"gs_std": "1", "wheel_speed_std": "[0.0035, 0.02, 0.02]"})]
MEMS_NOISE_KEYS = ["arw", "vrw", "gb_std", "ab_std", "gs_std", "as_std", "corr_time"]


def run_exact(args, name, apps):
    """Simulates the route without errors and runs both estimators with the
    MEMS noise of the seed-1 run's config (and the variants): EXACT/<name>/<variant>/{ekf,batch}."""
    sys.path.insert(0, os.path.join(ROOT, "scripts"))
    from smoother_experiments import run, variant
    data = os.path.join(args.exact, name)
    if not os.path.exists(os.path.join(data, "wheel_imu.yaml")):
        os.makedirs(data, exist_ok=True)
        run([os.path.join(apps, "wheelins_simulate"), "--config", os.path.join(ROOT, "data", name, "simulation.yaml"),
             "--no_errors", "--output", data, "--minloglevel=1"], os.path.join(data, "simulate.log"))
    mems_cfg = open(os.path.join(args.out, "sim", "%s_seed%d" % (name, args.first_seed), "paper.yaml")).read()
    noise = {}
    for key in MEMS_NOISE_KEYS:
        m = re.search(r"^\s*%s:\s*([^#\s]+)" % key, mems_cfg, re.M)
        if not m:
            sys.exit("%s_seed%d/paper.yaml: no imu_noise key %s" % (name, args.first_seed, key))
        noise[key] = m.group(1)
    for vname, extra in EXACT_VARIANTS:
        vdir = os.path.join(data, vname)
        os.makedirs(vdir, exist_ok=True)
        keys = dict(noise)
        keys.update(extra)
        cfg = variant(os.path.join(data, "wheel_imu.yaml"), os.path.join(vdir, "config.yaml"), keys)
        for est in ("ekf", "batch"):
            out = os.path.join(vdir, est)
            if not os.path.exists(os.path.join(out, "std.txt")):
                run([os.path.join(apps, "wheelins_run"), "--config", cfg, "--estimator", est, "--output", out,
                     "--minloglevel=1"], os.path.join(vdir, est + ".log"))


def analyse_exact(args, name):
    data = os.path.join(args.exact, name)
    truth = read_columns(os.path.join(data, "truth.txt"), 1)
    out = {}
    for vname, _ in EXACT_VARIANTS:
        vdir = os.path.join(data, vname)
        if not os.path.exists(os.path.join(vdir, "batch", "std.txt")):
            continue
        curves = {est: load_curves(os.path.join(vdir, est), truth, args.step_s, with_estimate=False)
                  for est in ("ekf", "batch")}
        r = predicted(curves, args, rng_seed=1)
        r["thirds"] = by_thirds(curves)
        r["above"] = ratio_above(curves)
        r["last_node"] = last_node(vdir)
        out[vname] = r
    return out


def pct(x):
    return "%.3f" % (100.0 * x)


def bootstrap_ratio(num, den, resamples=10000, seed=1):
    """95 % percentile interval of mean(num) / mean(den) over seeds drawn with replacement."""
    num, den = np.asarray(num), np.asarray(den)
    idx = np.random.default_rng(seed).integers(0, len(num), (resamples, len(num)))
    ratios = num[idx].mean(axis=1) / den[idx].mean(axis=1)
    return float(np.percentile(ratios, 2.5)), float(np.percentile(ratios, 97.5))


def labelled(results, exact, key):
    """(label, value of key) of every seed run and every noise-free variant."""
    rows = [("%s seed %d" % k, r[key]) for k, r in results.items()]
    return rows + [("%s noise-free, %s noise" % (n, v), r[key]) for n, ex in exact.items() for v, r in ex.items()]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="/tmp/wheelins_smoother_experiments",
                   help="the --out of scripts/smoother_experiments.py")
    p.add_argument("--exact", default=None,
                   help="noise-free runs (default OUT/exact): EXACT/<route>/<variant>/{ekf,batch}")
    p.add_argument("--build", default=None,
                   help="build folder: make the missing noise-free runs with its apps (else only read them)")
    p.add_argument("--seeds", type=int, default=5, help="number of seeds")
    p.add_argument("--first_seed", type=int, default=1)
    p.add_argument("--draws", type=int, default=2000, help="Monte Carlo draws per run")
    p.add_argument("--step_s", type=float, default=0.1, help="thinning of the IMU-rate outputs [s]")
    p.add_argument("--mc_step_s", type=float, default=1.0, help="Monte Carlo grid [s]")
    p.add_argument("--datasets", default=",".join(DATASETS))
    p.add_argument("--report", default=None, help="markdown file (default OUT/bound.md)")
    args = p.parse_args()
    args.exact = args.exact or os.path.join(args.out, "exact")
    datasets = args.datasets.split(",")
    results, exact = {}, {}
    for name in datasets:
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            run_dir = os.path.join(args.out, "sim", "%s_seed%d" % (name, seed))
            if not os.path.isdir(os.path.join(run_dir, "batch")):
                print("skipped (no outputs): %s" % run_dir, file=sys.stderr)
                continue
            results[(name, seed)] = analyse(run_dir, args, rng_seed=seed)
            print(name, seed, "done", flush=True)
        if args.build:
            run_exact(args, name, os.path.join(os.path.abspath(args.build), "apps"))
        exact[name] = analyse_exact(args, name)

    L = ["# Drift predicted by the estimators' covariances (scripts/smoother_bound.py)\n"]
    L.append("Drift MEAN %%, l = 100 m. measured: scores.json; predicted: from std.txt (rigid: E|z| x running "
             "max of sqrt(sN^2+sE^2); MC: %d independent-increment draws). max std ratio: the largest "
             "batch std / EKF std along the route (horizontal position, heading).\n" % args.draws)
    L.append("| dataset | seed | EKF measured | batch measured | measured ratio | EKF predicted rigid / MC | "
             "batch predicted rigid / MC | predicted ratio rigid / MC | max std ratio pos, heading |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for (name, seed), r in results.items():
        L.append("| %s | %d | %s | %s | %.2f | %s / %s | %s / %s | %.3f / %.3f | %.2f, %.2f |" % (
            name, seed, pct(r["ekf_measured"]), pct(r["batch_measured"]), r["batch_measured"] / r["ekf_measured"],
            pct(r["ekf_rigid"]), pct(r["ekf_mc"]), pct(r["batch_rigid"]), pct(r["batch_mc"]),
            r["batch_rigid"] / r["ekf_rigid"], r["batch_mc"] / r["ekf_mc"], r["above"]["pos"], r["above"]["psi"]))
    for name, ex in exact.items():
        for vname, r in ex.items():
            L.append("| %s noise-free, %s noise | - | - | - | - | %s / %s | %s / %s | %.3f / %.3f | %.2f, %.2f |" % (
                name, vname, pct(r["ekf_rigid"]), pct(r["ekf_mc"]), pct(r["batch_rigid"]), pct(r["batch_mc"]),
                r["batch_rigid"] / r["ekf_rigid"], r["batch_mc"] / r["ekf_mc"], r["above"]["pos"], r["above"]["psi"]))
    L.append("")
    L.append("| dataset | seeds | measured ratio of means (95 % bootstrap over seeds) | "
             "predicted ratio of means (own std's) rigid / MC | "
             "predicted ratio, truth-linearised (noise-free data, MEMS noise) rigid / MC | "
             "measured / predicted EKF (rigid, MC) | measured / predicted batch (rigid, MC) |")
    L.append("|---|---|---|---|---|---|---|")
    for name in datasets:
        rs = [r for (n, _), r in results.items() if n == name]
        if not rs:
            continue
        m = lambda k: float(np.mean([r[k] for r in rs]))
        ex = exact.get(name, {}).get("mems")
        exs = "%.3f / %.3f" % (ex["batch_rigid"] / ex["ekf_rigid"], ex["batch_mc"] / ex["ekf_mc"]) if ex else "n/a"
        lo, hi = bootstrap_ratio([r["batch_measured"] for r in rs], [r["ekf_measured"] for r in rs])
        L.append("| %s | %d | %.2f (%.2f-%.2f) | %.3f / %.3f | %s | %.2f, %.2f | %.2f, %.2f |" % (
            name, len(rs), m("batch_measured") / m("ekf_measured"), lo, hi, m("batch_rigid") / m("ekf_rigid"),
            m("batch_mc") / m("ekf_mc"), exs,
            m("ekf_measured") / m("ekf_rigid"), m("ekf_measured") / m("ekf_mc"),
            m("batch_measured") / m("batch_rigid"), m("batch_measured") / m("batch_mc")))
    L.append("")
    L.append("Heading consistency at the end over the seeds: RMS of the final heading error, the RMS of each "
             "estimator's own final heading std, and the mean normalised squared error (dpsi / std)^2 against "
             "its own std and against the truth-linearised std (1 when consistent).\n")
    L.append("| dataset | seeds | EKF RMS dpsi deg | EKF own std deg | EKF (dpsi/std)^2 own, truth-linearised | "
             "batch RMS dpsi deg | batch own std deg | batch (dpsi/std)^2 own, truth-linearised | "
             "truth-linearised std deg |")
    L.append("|---|---|---|---|---|---|---|---|---|")
    for name in datasets:
        rs = [r for (n, _), r in results.items() if n == name]
        ex = exact.get(name, {}).get("mems")
        if not rs or not ex:
            continue
        cells = []
        for est in ("ekf", "batch"):
            d = np.array([r[est + "_dpsi_end_deg"] for r in rs])
            own = np.array([r["last_node"]["psi_" + est] for r in rs])
            ref = ex["last_node"]["psi_" + est]
            cells.append("%.3f | %.3f | %.2f, %.2f" % (np.sqrt(np.mean(d ** 2)), np.sqrt(np.mean(own ** 2)),
                                                       np.mean((d / own) ** 2), np.mean((d / ref) ** 2)))
        L.append("| %s | %d | %s | %s | %.3f |" % (name, len(rs), cells[0], cells[1], ex["last_node"]["psi_ekf"]))
    L.append("")
    L.append("At the batch's last node (same data for both): horizontal std sqrt(sN^2+sE^2) m, heading std deg, "
             "in-plane gyro scale std (y, z) ppm.\n")
    L.append("| run | t node | EKF pos std | batch pos std | EKF heading std | batch heading std | "
             "EKF sg y, z | batch sg y, z |")
    L.append("|---|---|---|---|---|---|---|---|")
    for label, ln in labelled(results, exact, "last_node"):
        L.append("| %s | %.3f | %.4f | %.4f | %.3f | %.3f | %.0f, %.0f | %.0f, %.0f |" % (
            label, ln["t"], ln["s_ekf"], ln["s_batch"], ln["psi_ekf"], ln["psi_batch"],
            ln["sg_ekf"][1], ln["sg_ekf"][2], ln["sg_batch"][1], ln["sg_batch"][2]))
    L.append("")
    L.append("By thirds of the distance (RMS over the third): horizontal std and heading std of both, and "
             "the measured RMS horizontal errors.\n")
    L.append("| run | third | EKF std m | batch std m | EKF heading std deg | batch heading std deg | "
             "EKF error m | batch error m |")
    L.append("|---|---|---|---|---|---|---|---|")
    for label, ths in labelled(results, exact, "thirds"):
        for k, th in enumerate(ths):
            L.append("| %s | %d | %.3f | %.3f | %.3f | %.3f | %s | %s |" % (
                label, k + 1, th["s_ekf"], th["s_batch"], th["psi_ekf"], th["psi_batch"],
                "%.3f" % th["e_ekf"] if "e_ekf" in th else "-", "%.3f" % th["e_batch"] if "e_batch" in th else "-"))
    L.append("")
    L.append("Heading: the true mean in-plane gyro scale sbar (sensor_truth.yaml), the net yaw, the heading error "
             "sbar x net yaw it alone makes at the end, the measured final heading errors, the correlation along "
             "the route of the measured heading errors with that floor and with each other, and the drift MEAN "
             "of the position error the floor alone makes.\n")
    L.append("| dataset | seed | sbar ppm | net yaw deg | floor dpsi end deg | EKF dpsi end deg | batch dpsi end deg | "
             "corr(EKF, floor) | corr(batch, floor) | corr(EKF, batch) | floor drift % | EKF drift % | "
             "batch drift % |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (name, seed), r in results.items():
        L.append("| %s | %d | %.0f | %.0f | %.3f | %.3f | %.3f | %.2f | %.2f | %.2f | %s | %s | %s |" % (
            name, seed, r["sbar_ppm"], r["net_yaw_deg"], r["floor_dpsi_end_deg"], r["ekf_dpsi_end_deg"],
            r["batch_dpsi_end_deg"], r["heading_floor_corr_ekf"], r["heading_floor_corr_batch"],
            r["heading_corr"], pct(r["floor_drift"]), pct(r["ekf_measured"]), pct(r["batch_measured"])))
    L.append("")
    L.append("Check: drift MEAN recomputed here from vehicle.txt (at %.2f s) / scores.json: " % args.step_s +
             ", ".join("%s/%d ekf %s/%s batch %s/%s" % (n, s, pct(r["ekf_recomputed"]), pct(r["ekf_measured"]),
                                                       pct(r["batch_recomputed"]), pct(r["batch_measured"]))
                       for (n, s), r in results.items()) + "\n")
    text = "\n".join(L) + "\n"
    print(text)
    with open(args.report or os.path.join(args.out, "bound.md"), "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
