#!/usr/bin/python3
"""A gap in WID rear-hub files, native layout against the original Wheel-INS layout
(issue 21 item 3, docs/ekf.md "Gaps in original-layout files").

    /usr/bin/python3 scripts/original_layout_gaps.py --build build/<you> [--out DIR]
        [--gap 1.58] [--at 90] [--rates 120,200] [--zero_mount]

Imports each hub with wheelins_import_wid (native), rewrites it in the original
layout (axle on +x pointing right, reference clock, the importer's noise,
mount and ODO_std), cuts the same gap while driving --at s after the start in
both, and prints the extra final error of each layout (gapped run against the
same layout's whole run). --zero_mount: mount 0 in the native config and
MisalignAngle 0 in the original one. Needs ../shared/data/wid; writes only
into --out."""
import os, sys, subprocess, json, argparse
import numpy as np, yaml

FIELDS = 7
ap = argparse.ArgumentParser()
ap.add_argument("--build", required=True)
ap.add_argument("--out", default="/tmp/wheelins_original_layout_gaps")
ap.add_argument("--zero_mount", action="store_true")
ap.add_argument("--gap", type=float, default=1.58)
ap.add_argument("--at", type=float, default=90.0)   # s after the first sample of the selection
ap.add_argument("--rates", default="120,200")
ap.add_argument("--files", default="trial02/IMU2,trial02/IMU4,trial04/IMU2,trial04/IMU4,trial08/IMU2,trial08/IMU4")
ap.add_argument("--reimport", action="store_true")
ap.add_argument("--extra", default="", help="YAML mapping merged into the original configs")
args = ap.parse_args()
apps = os.path.join(args.build, "apps")
WID = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "..", "shared", "data", "wid")

def run(cmd, log):
    with open(log, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    return r.returncode

def axle_c(axis):
    s = -1.0 if axis[0] == "-" else 1.0
    i = "xyz".index(axis[-1])
    C = np.zeros((3, 3))
    C[0, i] = s; C[1, (i + 1) % 3] = 1.0; C[2, (i + 2) % 3] = s
    return C  # rows = w0 axes in b

def final(out_dir):
    tr = np.loadtxt(os.path.join(out_dir, "vehicle.txt"), comments="#", ndmin=2)
    return tr

def ekf(cfg_path, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    rc = run([os.path.join(apps, "wheelins_run"), "--config", cfg_path, "--estimator", "ekf",
              "--output", out_dir], os.path.join(out_dir, "run.log"))
    return rc, final(out_dir)

def extra(a, b):
    # horizontal distance at the last epoch of a, matched in b by time
    t = a[-1, 0]
    j = np.searchsorted(b[:, 0], t - 1e-9)
    j = min(j, len(b) - 1)
    return float(np.hypot(*(a[-1, 1:3] - b[j, 1:3]))), abs(b[j, 0] - t)

def path_length(tr):
    return float(np.sum(np.hypot(np.diff(tr[:, 1]), np.diff(tr[:, 2]))))

rates = [float(r) for r in args.rates.split(",")]
rows = []
for f in args.files.split(","):
    trial, hub = f.split("/")
    d = os.path.join(args.out, trial + "_" + hub)
    nat = os.path.join(d, "native")
    if args.reimport or not os.path.exists(os.path.join(nat, "config.yaml")):
        os.makedirs(nat, exist_ok=True)
        rc = run([os.path.join(apps, "wheelins_import_wid"), "--trial", os.path.join(WID, trial),
                  "--imu", hub, "--output", nat], os.path.join(d, "import.log"))
        assert rc == 0, rc
    cfg = yaml.safe_load(open(os.path.join(nat, "config.yaml")))
    if args.zero_mount:
        cfg["installation"]["mount_pitch"] = 0.0
        cfg["installation"]["mount_heading"] = 0.0
        nat_cfg = os.path.join(nat, "config_mount0.yaml")
        yaml.safe_dump(cfg, open(nat_cfg, "w"), sort_keys=False)
    else:
        nat_cfg = os.path.join(nat, "config.yaml")
    imu = np.fromfile(os.path.join(nat, "imu.bin"), dtype="<f8").reshape(-1, FIELDS)
    off = float(cfg["imu"]["time_offset"])
    t_ref = imu[:, 0] + off
    t0 = float(cfg["imu"]["start_time"]); t1 = float(cfg["imu"]["end_time"])
    inst = cfg["installation"]
    C = axle_c(inst["axle_axis"])
    left = inst.get("axle_direction", "right") == "left"
    F = np.diag([-1.0, -1.0, 1.0]) if left else np.eye(3)
    R = F @ C  # b -> b' (original layout: x = axle, pointing right)
    # gap: first time after t0+at with speed > 2 m/s for gap + 2 s
    r = float(inst["wheel_radius"])
    w_axle = imu[:, 1:4] @ C[0]
    speed = np.abs(w_axle) * r
    tg = None; start = None
    for i in np.nonzero(t_ref >= t0 + args.at)[0]:
        if speed[i] < 2.0: start = None; continue
        if start is None: start = t_ref[i]
        if t_ref[i] - start >= args.gap + 2.0: tg = start; break
    cut = (t_ref > tg) & (t_ref <= tg + args.gap)
    # native with gap
    imu[~cut].astype("<f8").tofile(os.path.join(nat, "imu_gap.bin"))
    cg = json.loads(json.dumps(cfg)); cg["imu"]["path"] = "imu_gap.bin"
    yaml.safe_dump(cg, open(os.path.join(nat, "config_gap.yaml"), "w"), sort_keys=False)
    # original layout data: reference clock, axes b'
    o = imu.copy(); o[:, 0] = t_ref
    o[:, 1:4] = imu[:, 1:4] @ R.T; o[:, 4:7] = imu[:, 4:7] @ R.T
    od = os.path.join(d, "orig"); os.makedirs(od, exist_ok=True)
    o.astype("<f8").tofile(os.path.join(od, "imu.bin"))
    o[~cut].astype("<f8").tofile(os.path.join(od, "imu_gap.bin"))
    n = cfg["imu_noise"]
    la = R @ np.array(inst.get("lever_arm", [0, 0, 0]), dtype=float)
    pitch = float(inst.get("mount_pitch", 0.0)) * (-1.0 if left else 1.0)
    heading = float(inst.get("mount_heading", 0.0))
    upd = cfg.get("updates", {})
    for rate in rates:
        for label, p in (("whole", "imu.bin"), ("gap", "imu_gap.bin")):
            oc = {"imupath": p, "outputpath": "./", "imudatalen": 7, "imudatarate": rate,
                  "starttime": t0, "endtime": t1,
                  "initposstd": [0.05] * 3, "initvelstd": [0.05] * 3, "initattstd": [1.0, 1.0, 1.0],
                  "imunoise": {"arw": n["arw"], "vrw": n["vrw"], "gbstd": n["gb_std"], "abstd": n["ab_std"],
                               "gsstd": n["gs_std"], "asstd": n["as_std"], "corrtime": n["corr_time"]},
                  "MisalignAngle": [0.0, pitch, heading], "WheelLA": [float(x) for x in la],
                  "ODO_std": upd.get("wheel_speed_std"), "ODO_dt": float(upd.get("interval", 0.5)),
                  "Wheel_Radius": r, "ifCompVel": True}
            if args.extra: oc.update(yaml.safe_load(args.extra))
            yaml.safe_dump(oc, open(os.path.join(od, "orig_%g_%s.yaml" % (rate, label)), "w"), sort_keys=False)
    res = {}
    res["nat_whole"] = ekf(nat_cfg, os.path.join(d, "run_nat_whole"))
    res["nat_gap"] = ekf(os.path.join(nat, "config_gap.yaml"), os.path.join(d, "run_nat_gap"))
    for rate in rates:
        for label in ("whole", "gap"):
            res["orig%g_%s" % (rate, label)] = ekf(os.path.join(od, "orig_%g_%s.yaml" % (rate, label)),
                                                  os.path.join(d, "run_orig%g_%s" % (rate, label)))
    dist = path_length(res["nat_whole"][1])
    line = "%s %s gap %.2f s at %.1f s (ref clock; %.1f s in), dist %.0f m:" % (trial, hub, args.gap, tg, tg - t0, dist)
    e, dt = extra(res["nat_gap"][1], res["nat_whole"][1])
    line += " native extra %.2f m (%.2f %%) rc %d/%d;" % (e, 100 * e / dist, res["nat_whole"][0], res["nat_gap"][0])
    for rate in rates:
        a = res["orig%g_gap" % rate]; b = res["orig%g_whole" % rate]
        e2, _ = extra(a[1], b[1])
        # original whole vs native whole, after the heading: final distance from start
        line += " orig@%g extra %.2f m (%.2f %%) rc %d/%d;" % (rate, e2, 100 * e2 / dist, b[0], a[0])
    print(line, flush=True)
