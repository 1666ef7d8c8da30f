#!/usr/bin/python3
"""GNSS-aided WID trials with GNSS outages (issue 19 item 7; docs/wid.md "GNSS-aided runs with outages").

For each WID trial and hub IMU it imports the trial (wheelins_import_wid:
imu.bin, truth.txt, gnss.txt and the config's `gnss:` section), then runs
the EKF, the sliding window and the batch (wheelins_run) with the RTK fixes
as the aid and outages cut from them (`gnss.outages`), and scores the runs
inside the outages against the withheld fixes (wheelins_score --outages;
truth.txt is the antenna at the same 5 Hz epochs as gnss.txt).

Outage schedule (both phases on every run pair): S = the end of the
initial standstill (start_time + initial.static_duration); phase A
{length L, period P, first S - t0 + F}, phase B the same shifted by L
(so phase B's outages cover phase A's GNSS); `count` keeps only the
outages that end at least 2 s before the IMU's end (no clipped outage).
Defaults L = 25 s, P = 50 s, F = 10 s.

The compared point. truth.txt is the GNSS antenna; vehicle.txt is the
wheel centre with the vehicle attitude C_n_v. WID does not document the
antenna's lever arm, so it is fitted per trial and hub over the whole
trial, without any estimator that uses the GNSS, and each trial is run
with the mean of its hub's fits on the OTHER trials (leave_one_out: no
epoch of the scored trial, withheld or not, enters its lever arm; a fit
from only one phase's epochs outside its outages was unstable in ly)
(conventions.h: v = x forward, y right, z down; psi the vehicle
heading, omega = dpsi/dt the yaw rate, l = [lx, ly, 0] the antenna from
the wheel centre in v). A rear wheel's centre moves along its plane at
speed V (no lateral slip), so the antenna's velocity in v is
    v_ant = [V - omega ly, omega lx]
and its course chi and speed s satisfy, to first order in omega l / V,
    WrapPi(chi - psi) = a + b t + lx (omega / V)       (1)
    s - V             = c V - ly omega                  (2)
chi, s from truth.txt's velocity; psi, V, omega from the dead-reckoning
EKF run (the importer's config without `gnss:`) at the truth epochs; a, b
absorb its heading offset and drift, c its radius scale error. (1) and (2)
are least-squares fits over the epochs faster than --lever_min_speed,
refitted without the residuals beyond 4 robust sigmas (robust_fit). The
vertical component is not observable this way and is 0 (the scores are
horizontal: with roll/pitch theta of a few degrees it moves the antenna
by lz sin(theta), a few cm). Each run is made twice: with the estimate
(gnss.lever_arm = l, initial.position = -C_n_v(psi0) l, i.e. the wheel
centre when the antenna is at the n origin, scored as the antenna
p_wheel + C_n_v l: wheelins_score --estimate_frame vehicle --lever_arm)
and with l = 0 (the import's config as written: the aid and the scores
treat the antenna as the wheel centre), which measures what the lever arm
is worth.

Checks on every outage run (a failure stops the script naming the run):
the truth epochs inside the applied outages (gnss_outages.txt) equal the
fixes the run withheld (its summary's "N withheld in K outages"), i.e. the
scores inside an outage use only withheld epochs, and the outages are on
the truth's clock. Runs that exit 3 (the EKF diverged and recovered), a
batch that exits 1 (not converged, or its marginal std failed) and the
events of every run are recorded in the JSON and listed under the tables.
Every GNSS-aided run has updates.interval = --interval (0.2 s): the
batch's nodes sit at the measurement epochs, and 0.5 s apart inside an
outage its solve did not converge on trial02.

Usage (from the source tree; the WID recordings and all outputs stay in --work):
  /usr/bin/python3 scripts/wid_outages.py [--build build/<you>] [--wid ../shared/data/wid]
      [--work /tmp/wid_outages] [--hubs IMU2,IMU4] [--length 25 --period 50 --first 10]
      [--interval 0.2] [--lever_min_speed 2] [--update-doc]
  /usr/bin/python3 scripts/wid_outages.py --from_json W1/wid_outages.json,W2/wid_outages.json
The outputs: --work/<trial>_<hub>/ (the import, dr/ the dead reckoning,
<phase>_<est|zero>_<outages|full>.yaml and _<estimator>/ the runs,
score_*.json), --work/wid_outages.json (everything the tables use).
--update-doc writes the tables into docs/wid.md between the markers
"<!-- wid_outages.py: begin/end -->". Exits 0 with SKIPPED when the WID
folder is absent.
"""
import argparse
import json
import math
import os
import re
import sys

import numpy as np
import yaml

from gap_experiments import run          # the same subprocess helper
from wid_results import add_wid_args, wid_apps, write_doc_block  # shared with the DR table

TRIALS = ["trial02", "trial04", "trial08"]
ESTIMATORS = [  # (label, wheelins_run --estimator, trajectory file)
    ("EKF", "ekf", "vehicle.txt"),
    ("window", "smoother", "vehicle.txt"),
    ("window smoothed", "smoother", "vehicle_smoothed.txt"),
    ("batch", "batch", "vehicle.txt"),
]
PHASES = ["A", "B"]
DIFF_HALF_WINDOW = 0.2  # [s] half the truth's central-difference window (5 Hz fixes)
END_MARGIN = 2.0
OUTLIER_MADS = 4.0      # robust_fit's rejection threshold        # [s] an outage must end this long before the IMU's end
BEGIN = "<!-- wid_outages.py: begin -->"
END = "<!-- wid_outages.py: end -->"
WITHHELD = re.compile(r"(\d+) withheld in (\d+) outages")


def load_table(path):
    return np.loadtxt(path, comments="#", ndmin=2)


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def inside(t, outages):
    m = np.zeros(len(t), dtype=bool)
    for s, e in outages:
        m |= (t >= s) & (t < e)
    return m


def schedule(cfg, args, phase):
    """The phase's gnss.outages mapping (see the module comment)."""
    t0 = cfg["imu"]["start_time"]
    t_end = cfg["imu"]["end_time"]
    first = cfg["initial"]["static_duration"] + args.first + (args.length if phase == "B" else 0.0)
    count = int(math.floor((t_end - END_MARGIN - t0 - first - args.length) / args.period)) + 1
    if count < 1:
        sys.exit("no outage of %g s fits after %g s in [%g, %g]" % (args.length, first, t0, t_end))
    return {"length": args.length, "period": args.period, "first": round(first, 3), "count": count}


def intervals(sched, t0):
    return [(t0 + sched["first"] + k * sched["period"],
             t0 + sched["first"] + k * sched["period"] + sched["length"]) for k in range(sched["count"])]


def robust_fit(x, y):
    """Least squares of y = x c, refitted without the residuals beyond
    OUTLIER_MADS robust sigmas (1.4826 MAD) of the first fit: the antenna's
    course and speed by central differences have jumps (trial04: 13-27 deg
    course errors at single epochs). Returns c and the kept residuals."""
    keep = np.ones(len(y), dtype=bool)
    for _ in range(2):
        c, *_ = np.linalg.lstsq(x[keep], y[keep], rcond=None)
        r = y - x @ c
        keep = np.abs(r) <= OUTLIER_MADS * 1.4826 * np.median(np.abs(r - np.median(r)))
    c, *_ = np.linalg.lstsq(x[keep], y[keep], rcond=None)
    return c, (y - x @ c)[keep]


def lever_arm(truth, dr, outages, min_speed):
    """Horizontal antenna lever arm [lx, ly] in v from fits (1) and (2)."""
    t = truth[:, 0]
    keep = ~inside(t, outages) & (t > dr[0, 0]) & (t < dr[-1, 0])
    t = t[keep]
    v_ant = truth[keep, 4:6]
    chi = np.arctan2(v_ant[:, 1], v_ant[:, 0])
    s = np.hypot(v_ant[:, 0], v_ant[:, 1])
    # The truth's velocity is a central difference over its neighbours
    # (+-0.2 s at 5 Hz): psi, V and omega of the dead reckoning over the
    # same window.
    psi_dr = np.unwrap(np.radians(dr[:, 9]))
    h = DIFF_HALF_WINDOW
    psi = np.interp(t, dr[:, 0], psi_dr)
    omega = (np.interp(t + h, dr[:, 0], psi_dr) - np.interp(t - h, dr[:, 0], psi_dr)) / (2 * h)
    dn = np.interp(t + h, dr[:, 0], dr[:, 1]) - np.interp(t - h, dr[:, 0], dr[:, 1])
    de = np.interp(t + h, dr[:, 0], dr[:, 2]) - np.interp(t - h, dr[:, 0], dr[:, 2])
    speed = np.hypot(dn, de) / (2 * h)
    fast = speed > min_speed
    t, chi, s, psi, omega, speed = (x[fast] for x in (t, chi, s, psi, omega, speed))
    y1 = wrap(chi - psi)
    x1 = np.column_stack([np.ones_like(t), t - t[0], omega / speed])
    c1, r1 = robust_fit(x1, y1)
    x2 = np.column_stack([speed, -omega])
    c2, r2 = robust_fit(x2, s - speed)
    return {"lx": float(c1[2]), "ly": float(c2[1]), "epochs": int(len(t)),
            "course_outliers": int(len(t) - len(r1)), "speed_outliers": int(len(t) - len(r2)),
            "heading_offset_deg": float(math.degrees(c1[0])), "scale": float(c2[0]),
            "rms_course_deg": float(math.degrees(np.sqrt(np.mean(r1 ** 2)))),
            "rms_speed_m_s": float(np.sqrt(np.mean(r2 ** 2)))}


def write_config(cfg, path, gnss_outages, lever, interval=None):
    c = json.loads(json.dumps(cfg))  # deep copy
    if lever is None:
        del c["gnss"]
    else:
        c["updates"]["interval"] = interval
        lx, ly = lever
        psi0 = math.radians(c["initial"]["vehicle_heading"])
        c["gnss"]["lever_arm"] = [lx, ly, 0.0]
        # The wheel centre when the antenna is at the n origin: -C_n_v l (level).
        c["initial"]["position"] = [-(math.cos(psi0) * lx - math.sin(psi0) * ly),
                                    -(math.sin(psi0) * lx + math.cos(psi0) * ly), 0.0]
        if gnss_outages is not None:
            c["gnss"]["outages"] = gnss_outages
    with open(path, "w") as f:
        yaml.safe_dump(c, f, default_flow_style=None, sort_keys=False)


def score(apps, ds, traj, lever, outage_file, name):
    out = os.path.join(ds, "score_%s.json" % name)
    cmd = [os.path.join(apps, "wheelins_score"), "--estimate", traj, "--truth",
           os.path.join(ds, "truth.txt"), "--estimate_frame", "vehicle", "--align", "none",
           "--lever_arm", "%.6f,%.6f,0" % tuple(lever), "--outages", outage_file, "--json", out,
           "--events", "none"]
    run(cmd, out.replace(".json", ".log"))
    with open(out) as f:
        return json.load(f)


def check_withheld(ds, run_dir, truth_t, name):
    """The truth epochs inside the applied outages are the withheld fixes."""
    applied = load_table(os.path.join(run_dir, "gnss_outages.txt"))
    m = WITHHELD.search(open(os.path.join(run_dir, "summary.txt")).read())
    in_truth = int(inside(truth_t, applied).sum())
    if not m or int(m.group(1)) != in_truth or int(m.group(2)) != len(applied):
        sys.exit("%s: %s truth epochs inside the %d outages, summary says %s"
                 % (name, in_truth, len(applied), m.group(0) if m else "nothing"))
    return [(float(a), float(b)) for a, b in applied], in_truth


def events(run_dir):
    j = json.load(open(os.path.join(run_dir, "scores.json"))) if os.path.exists(
        os.path.join(run_dir, "scores.json")) else {}
    return j.get("events", {}).get("counts", {})


def prepare(apps, args, trial, hub):
    """Imports the trial, runs the dead reckoning, fits the lever arm over the whole trial."""
    ds = os.path.join(args.work, "%s_%s" % (trial, hub))
    os.makedirs(ds, exist_ok=True)
    run([os.path.join(apps, "wheelins_import_wid"), "--trial", os.path.join(args.wid, trial),
         "--imu", hub, "--output", ds], os.path.join(ds, "import.log"))
    cfg = yaml.safe_load(open(os.path.join(ds, "config.yaml")))
    # Dead reckoning: the importer's config without the aid.
    write_config(cfg, os.path.join(ds, "dr.yaml"), None, None)
    run([os.path.join(apps, "wheelins_run"), "--config", os.path.join(ds, "dr.yaml"), "--estimator",
         "ekf", "--output", os.path.join(ds, "dr"), "--progress", "off"], os.path.join(ds, "dr.log"))
    truth = load_table(os.path.join(ds, "truth.txt"))
    dr = load_table(os.path.join(ds, "dr", "vehicle.txt"))
    res = {"trial": trial, "hub": hub, "ds": ds, "cfg": cfg, "phases": {}, "runs": {},
           "lever_fit": lever_arm(truth, dr, [], args.lever_min_speed)}
    # Dead-reckoning figures beside them (wid_results.py's protocol and yaw-fit final).
    for name, align in (("protocol", "none"), ("yaw", "yaw")):
        out = os.path.join(ds, "dr_%s.json" % name)
        run([os.path.join(apps, "wheelins_score"), "--estimate", os.path.join(ds, "dr", "traj.txt"),
             "--truth", os.path.join(ds, "truth.txt"), "--config", os.path.join(ds, "dr.yaml"),
             "--align", align, "--json", out], out.replace(".json", ".log"))
        s = json.load(open(out))
        res["dr_%s_final_pct" % name] = s["horizontal_final_pct"]
        res["distance_m"] = s["distance_m"]
    return res


def leave_one_out(results, r):
    """The lever arm of r's hub: the mean of the whole-trial fits of the OTHER trials."""
    others = [o["lever_fit"] for o in results if o["hub"] == r["hub"] and o["trial"] != r["trial"]]
    if not others:
        sys.exit("wid_outages.py: the lever arm of %s needs another trial of that hub" % r["hub"])
    return (float(np.mean([o["lx"] for o in others])), float(np.mean([o["ly"] for o in others])))


def runs(apps, args, res, lever_est):
    """The GNSS-aided runs of one trial and hub, scored."""
    ds, cfg = res["ds"], res["cfg"]
    truth_t = load_table(os.path.join(ds, "truth.txt"))[:, 0]
    res["lever"] = lever_est
    for phase in PHASES:
        sched = schedule(cfg, args, phase)
        res["phases"][phase] = {"schedule": sched}
        for lv_name, lever in (("est", lever_est), ("zero", (0.0, 0.0))):
            for aid in ("outages", "full"):
                cname = "%s_%s_%s" % (phase, lv_name, aid)
                conf = os.path.join(ds, cname + ".yaml")
                write_config(cfg, conf, sched if aid == "outages" else None, lever, args.interval)
                for est in sorted({e[1] for e in ESTIMATORS}):
                    rd = os.path.join(ds, "%s_%s" % (cname, est))
                    # A batch that does not converge (exit 1, smoother.max_iterations) is
                    # recorded, not fatal: a finding on real data.
                    rc = run([os.path.join(apps, "wheelins_run"), "--config", conf, "--estimator",
                              est, "--output", rd, "--progress", "off"], rd + ".log",
                             ok=(0, 1, 3) if est == "batch" else (0, 3))
                    entry = {"exit": rc}
                    if rc == 1:
                        entry["error"] = open(rd + ".log").read().strip().splitlines()[-1]
                    else:
                        entry["events"] = events(rd)
                        if aid == "outages":
                            applied, withheld = check_withheld(ds, rd, truth_t, rd)
                            res["phases"][phase]["applied"] = applied
                            res["phases"][phase]["withheld"] = withheld
                    res["runs"]["%s/%s" % (cname, est)] = entry
        for lv_name, lever in (("est", lever_est), ("zero", (0.0, 0.0))):
            # The full-aid run is scored inside the same outages (and outside
            # them, on the same epochs) as the outage run.
            of = os.path.join(ds, "%s_%s_outages_ekf" % (phase, lv_name), "gnss_outages.txt")
            for aid in ("outages", "full"):
                cname = "%s_%s_%s" % (phase, lv_name, aid)
                for label, est, traj in ESTIMATORS:
                    key = "%s/%s/%s" % (cname, label, traj)
                    if res["runs"]["%s/%s" % (cname, est)]["exit"] == 1:
                        res["runs"][key] = {"failed": True}
                        continue
                    rd = os.path.join(ds, "%s_%s" % (cname, est))
                    s = score(apps, ds, os.path.join(rd, traj), lever, of,
                              "%s_%s_%s" % (cname, est, traj.split(".")[0]))
                    res["runs"][key] = {"outages": s["outages"]}
    del res["cfg"]
    return res


def pooled(res, lv_name, label, traj, aid):
    """Both phases' outages of one estimator pooled (evaluation/outages.h
    figures); None when a run of it failed."""
    largest, dist, out_sq, out_n = [], [], 0.0, 0
    for phase in PHASES:
        r = res["runs"]["%s_%s_%s/%s/%s" % (phase, lv_name, aid, label, traj)]
        if r.get("failed"):
            return None
        o = r["outages"]
        largest += [x["largest_horizontal_m"] for x in o["list"]]
        dist += [x["distance_m"] for x in o["list"]]
        if o["outside_epochs"]:
            out_sq += o["outside_epochs"] * o["outside_horizontal_rms_m"] ** 2
            out_n += o["outside_epochs"]
    largest = np.array(largest)
    return {"count": len(largest), "rms": float(np.sqrt(np.mean(largest ** 2))),
            "max": float(largest.max()), "pct": float(100 * largest.sum() / sum(dist)),
            "outside": float(math.sqrt(out_sq / out_n)) if out_n else float("nan")}


def cells(p, keys, fmt="%.3f"):
    return ["failed"] * len(keys) if p is None else [fmt % p[k] for k in keys]


def odd_runs(r):
    """The runs of r that failed or had events, grouped by what happened."""
    groups = {}
    for k, v in r["runs"].items():
        if "exit" not in v:
            continue
        err = v.get("error", "")
        if "did not converge" in err:
            why = "batch not converged in smoother.max_iterations:"
        elif "not positive definite" in err:
            why = "batch marginal std not positive definite:"
        elif err:
            why = "failed (%s):" % err
        elif v["exit"] != 0 or any(v["events"].values()):
            why = "exit %d, events %s:" % (v["exit"], ", ".join(
                "%d %s" % (n, e) for e, n in v["events"].items() if n))
        else:
            continue
        groups.setdefault(why, []).append(k)
    return groups


def tables(results, args):
    lines = ["Schedule: %g s outages every %g s, phase A from %g s after the end of the initial "
             "standstill, phase B shifted by %g s; both phases pooled per run (N outages); "
             "`updates.interval` %g s; lever arm l of each trial: the mean of its hub's "
             "whole-trial fits on the other two trials." % (args.length, args.period, args.first,
                                                            args.length, args.interval), "",
             "| trial | hub | estimator | N | largest horizontal RMS [m] | largest MAX [m] | sum largest / "
             "distance [%] | RMS outside, same run [m] | RMS outside, run without outages [m] | "
             "largest RMS with l = 0 [m] | RMS outside without outages, l = 0 [m] |",
             "|" + "---|" * 11]
    for r in results:
        for label, _, traj in ESTIMATORS:
            a = pooled(r, "est", label, traj, "outages")
            row = [r["trial"], r["hub"], label, "%d" % (a["count"] if a else 0)]
            row += cells(a, ["rms", "max", "pct", "outside"])
            row += cells(pooled(r, "est", label, traj, "full"), ["outside"])
            row += cells(pooled(r, "zero", label, traj, "outages"), ["rms"])
            row += cells(pooled(r, "zero", label, traj, "full"), ["outside"])
            lines.append("| " + " | ".join(row) + " |")
    lines += ["", "| trial | hub | distance [m] | dead reckoning final, protocol / yaw fit [%] | "
              "outages A; B [s] | withheld fixes A / B | whole-trial fit lx, ly [m] | fit epochs "
              "(course / speed outliers) | course / speed residual RMS [deg, m/s] | DR heading "
              "offset [deg] | l used (other trials) [m] |", "|" + "---|" * 11]
    for r in results:
        f = r["lever_fit"]
        ph = [r["phases"][p] for p in PHASES]
        lines.append("| %s | %s | %.0f | %.2f / %.2f | %s | %s | %+.3f, %+.3f | %d (%d / %d) | "
                     "%.2f / %.3f | %+.2f | %+.3f, %+.3f |" % (
                         r["trial"], r["hub"], r["distance_m"], r["dr_protocol_final_pct"],
                         r["dr_yaw_final_pct"],
                         "; ".join(", ".join("%.1f-%.1f" % tuple(iv) for iv in p["applied"]) for p in ph),
                         " / ".join("%d" % p["withheld"] for p in ph), f["lx"], f["ly"], f["epochs"],
                         f["course_outliers"], f["speed_outliers"], f["rms_course_deg"],
                         f["rms_speed_m_s"], f["heading_offset_deg"], r["lever"][0], r["lever"][1]))
    lines += ["", "Runs that failed or had events (A/B: phase, est/zero: lever arm, outages/full: "
              "with or without them):"] + ["- %s %s: %s" % (r["trial"], r["hub"], "; ".join(
                  "%s %s" % (why, ", ".join(keys)) for why, keys in odd_runs(r).items()))
                  for r in results if odd_runs(r)]
    return "\n".join(lines) + "\n"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    src = os.path.dirname(here)
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_wid_args(ap, src, "/tmp/wid_outages")
    ap.add_argument("--trials", default=",".join(TRIALS))
    ap.add_argument("--hubs", default="IMU2,IMU4", help="hub IMUs (IMU1..IMU4)")
    ap.add_argument("--length", type=float, default=25.0, help="outage length L [s]")
    ap.add_argument("--period", type=float, default=50.0, help="outage period P [s]")
    ap.add_argument("--first", type=float, default=10.0,
                    help="phase A's first outage F [s] after the end of the initial standstill")
    ap.add_argument("--lever_min_speed", type=float, default=2.0,
                    help="lever-arm fits use epochs faster than this [m/s]")
    ap.add_argument("--interval", type=float, default=0.2,
                    help="updates.interval of the GNSS-aided runs [s] (the batch's node spacing "
                         "inside an outage; docs/wid.md 'GNSS outages')")
    ap.add_argument("--from_json", default="",
                    help="comma-separated wid_outages.json files of earlier runs (same schedule): "
                         "no run, only their tables (e.g. the rear and front hubs run apart)")
    ap.add_argument("--update-doc", action="store_true", help="write the tables into docs/wid.md")
    a = ap.parse_args()
    if a.period < 2 * a.length:
        sys.exit("wid_outages.py: --period must be at least 2 x --length (phase B is shifted by L)")
    if a.from_json:
        results = [r for p in a.from_json.split(",") for r in json.load(open(p))]
        return publish(results, a, src)
    apps = wid_apps(a, "wid_outages.py")
    if apps is None:
        return 0
    results = [prepare(apps, a, trial, hub) for trial in a.trials.split(",")
               for hub in a.hubs.split(",")]
    levers = [leave_one_out(results, r) for r in results]
    for r, lever in zip(results, levers):
        runs(apps, a, r, lever)
        print("%s %s done" % (r["trial"], r["hub"]), file=sys.stderr)
    with open(os.path.join(a.work, "wid_outages.json"), "w") as f:
        json.dump(results, f, indent=1)
    return publish(results, a, src)


def publish(results, a, src):
    """Prints the tables; --update-doc writes them into docs/wid.md."""
    t = tables(results, a)
    print(t)
    if a.update_doc:
        write_doc_block(os.path.join(src, "docs", "wid.md"), BEGIN, END, t, "wid_outages.py")
    return 0


if __name__ == "__main__":
    sys.exit(main())
