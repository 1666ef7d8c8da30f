#!/usr/bin/python3
"""Decimated per-epoch series of one run for the report's plots (series.npz).

  series.py --dir JOBDIR --input wheel|body [--sensor-truth FILE] [--max-points N]

reads JOBDIR/status.json (run_job.py: the output folder, the truth, the
scores file, the trajectory) and writes JOBDIR/series.npz; for a failed run
an npz with only `failed` (the plots name it).

Reads the run's outputs (estimation/outputs.h, docs/ekf.md "Outputs"): vehicle.txt
(t, x y z [m], vx vy vz [m/s], roll pitch yaw [deg] of C_n_v), imuerror.txt
(t, b_g [deg/h] x3, b_a [mGal] x3, s_g [ppm] x3, s_a [ppm] x3) and std.txt
(t, dr x3, dv x3, phi x3, b_g x3, b_a x3, s_g x3, s_a x3), and the truth
(`wheelins-truth v1`, docs/formats.md: t, p_wheel_n(3), v_wheel_n(3),
rpy_vehicle(3), rpy_imu(3), p_imu_n(3), distance). The estimate is aligned
with the alignment the scoring used (scores.json align_yaw_deg, align_t*_m;
evaluation/alignment.h: p_aligned = Rz(yaw) p + t, psi + yaw), so the
plotted errors are the scored ones; for a run with GNSS outages (status.json
"outages", run_job.py) the horizontal error is also stored unaligned
(horizontal_error_unaligned, as the outages are scored: evaluation/outages.h)
with the outages ([[start, end], ...] [s]). The true IMU errors are the realised
turn-on values of sensor_truth.yaml (docs/datasets.md); the slow
Gauss-Markov drift on top is not in that file.
Frames: wheelins_core/include/wheelins/core/conventions.h (n = NED).
"""
import argparse
import json
import os
import sys

import numpy as np
import yaml

TRUTH_MAGIC = "# wheelins-truth"
# Columns (0-based) of the files above.
V_T, V_N, V_E, V_YAW = 0, 1, 2, 9
TR_T, TR_N, TR_E, TR_YAW, TR_DIST = 0, 1, 2, 9, 16
IE_BG, IE_SG = slice(1, 4), slice(7, 10)
STD_BG, STD_SG = slice(10, 13), slice(16, 19)
SENSOR_SECTION = {"wheel": "wheel_imu", "body": "body_imu"}


def _load(path, min_cols):
    data = np.loadtxt(path, comments="#", ndmin=2)
    if data.shape[0] == 0 or data.shape[1] < min_cols:
        raise ValueError("%s: expected at least %d columns, got %s" % (path, min_cols, data.shape))
    return data


def _pick(n, max_points):
    return np.unique(np.linspace(0, n - 1, min(n, max_points)).astype(int))


def wrap_deg(x):
    return (np.asarray(x) + 180.0) % 360.0 - 180.0


def sensor_truth_errors(path, input_kind):
    """(gyro bias [deg/h] x3, gyro scale [ppm] x3) of sensor_truth.yaml, or NaNs."""
    nan = np.full(3, np.nan)
    if not path or not os.path.isfile(path):
        return nan, nan
    with open(path) as f:
        st = yaml.safe_load(f) or {}
    gyro = (st.get(SENSOR_SECTION[input_kind]) or {}).get("gyro") or {}
    bias = np.array(gyro["bias"], float) if "bias" in gyro else nan
    scale = np.array(gyro["scale"], float) if "scale" in gyro else nan
    return bias, scale


def extract(out_dir, trajectory, truth_path, scores, sensor_truth, input_kind, npz_path, max_points=3000,
            outages=()):
    """Writes npz_path from the run's folder; `trajectory` is its vehicle file (vehicle.txt layout)."""
    arrays = {}
    vehicle = _load(os.path.join(out_dir, trajectory), 10)
    idx = _pick(vehicle.shape[0], max_points)
    v = vehicle[idx]
    yaw = np.radians(scores.get("align_yaw_deg") or 0.0)
    t_align = np.array([scores.get("align_tx_m") or 0.0, scores.get("align_ty_m") or 0.0])
    rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    ne = v[:, [V_N, V_E]] @ rot.T + t_align
    arrays["t"] = v[:, V_T]
    arrays["est_ne"] = ne
    has_truth = bool(truth_path) and os.path.isfile(truth_path)
    if has_truth:
        with open(truth_path) as f:
            has_truth = f.readline().startswith(TRUTH_MAGIC)
    if has_truth:
        tr = _load(truth_path, 17)
        ti = tr[_pick(tr.shape[0], max_points)]
        arrays["truth_ne"] = ti[:, [TR_N, TR_E]]
        t = v[:, V_T]
        inside = (t >= tr[0, TR_T]) & (t <= tr[-1, TR_T])
        tn = np.interp(t, tr[:, TR_T], tr[:, TR_N])
        te = np.interp(t, tr[:, TR_T], tr[:, TR_E])
        dist = np.interp(t, tr[:, TR_T], tr[:, TR_DIST])
        # Unwrap the true yaw before interpolating across +-180 deg.
        tyaw = np.degrees(np.interp(t, tr[:, TR_T], np.unwrap(np.radians(tr[:, TR_YAW]))))
        herr = np.hypot(ne[:, 0] - tn, ne[:, 1] - te)
        hdg = wrap_deg(v[:, V_YAW] + np.degrees(yaw) - tyaw)
        herr[~inside] = np.nan
        hdg[~inside] = np.nan
        arrays.update(distance=dist, horizontal_error=herr, heading_error=hdg)
        if len(outages):
            raw = np.hypot(v[:, V_N] - tn, v[:, V_E] - te)
            raw[~inside] = np.nan
            arrays.update(horizontal_error_unaligned=raw,
                          outages=np.asarray(outages, float).reshape(-1, 2))
    ie_path, std_path = os.path.join(out_dir, "imuerror.txt"), os.path.join(out_dir, "std.txt")
    if os.path.isfile(ie_path) and os.path.isfile(std_path):
        ie, sd = _load(ie_path, 13), _load(std_path, 22)
        i_ie, i_sd = _pick(ie.shape[0], max_points), _pick(sd.shape[0], max_points)
        arrays.update(ie_t=ie[i_ie, 0], bg=ie[i_ie, IE_BG], sg=ie[i_ie, IE_SG],
                      std_t=sd[i_sd, 0], bg_std=sd[i_sd, STD_BG], sg_std=sd[i_sd, STD_SG])
    bg_true, sg_true = sensor_truth_errors(sensor_truth, input_kind)
    arrays.update(bg_true=bg_true, sg_true=sg_true, imu=np.array(input_kind))
    np.savez_compressed(npz_path, **arrays)
    return arrays


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    p.add_argument("--dir", required=True)
    p.add_argument("--input", default="wheel", choices=sorted(SENSOR_SECTION))
    p.add_argument("--sensor-truth", default="")
    p.add_argument("--max-points", type=int, default=3000)
    a = p.parse_args(argv)
    with open(os.path.join(a.dir, "status.json")) as f:
        st = json.load(f)
    npz = os.path.join(a.dir, "series.npz")
    if st["status"] != "ok":
        np.savez_compressed(npz, failed=np.array(True))
        return 0
    scores = {}
    scores_path = os.path.join(st["output"], st["scores_file"])
    if os.path.isfile(scores_path):
        with open(scores_path) as f:
            scores = json.load(f)
    try:
        extract(st["output"], st["trajectory"], st["truth"], scores, a.sensor_truth, a.input, npz, a.max_points,
                st.get("outages") or [])
    except (OSError, ValueError, KeyError) as e:  # unreadable outputs: the plots say so
        print("series.py: %s: %s" % (a.dir, e), file=sys.stderr)
        np.savez_compressed(npz, failed=np.array(True), error=np.array(str(e)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
