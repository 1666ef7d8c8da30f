#!/usr/bin/python3
"""Regenerates the WID results table of docs/wid.md ("Results").

For each of the three WID trials it imports (wheelins_import_wid) every hub
IMU (IMU1..IMU4), one radial IMU and the chassis IMU CAR (ODO/INS baseline,
wheel speed from one rear hub IMU), runs the EKF (wheelins_run --estimator
ekf) and scores the trajectory against the RTK positions (wheelins_score)
with the paper's drift rate for l = 100 m and l = 50 m and the final
horizontal error as % of the distance, under two alignments:
  protocol  --align none: nothing fitted. The run starts at the first GNSS
            epoch (the n origin) with the initial heading the importer took
            from the reference track (initial.vehicle_heading), so the
            estimate is already in the reference frame.
  yaw       --align yaw: a rotation about the vertical through the start
            point only (the initial heading from the antenna track is
            uncertain by about a degree).
Heading is not scored (the reference has no attitude).

Usage (from the source tree):
  /usr/bin/python3 scripts/wid_results.py [--build build/<you>] [--wid ../shared/data/wid]
      [--work /tmp/wid_ds] [--update-doc]
The WID recordings are never written into the tree: the datasets and run
outputs go to --work; --update-doc replaces the "## Results" table block of
docs/wid.md (between the markers) with the new table. Exits 0 with a clear
message when the WID folder is absent.
"""
import argparse
import json
import os
import statistics
import sys

from gap_experiments import run  # the subprocess helper of the WID scripts

TRIALS = ["trial02", "trial04", "trial08"]
HUBS = ["IMU1", "IMU2", "IMU3", "IMU4"]
REAR = {"IMU2", "IMU4"}
RADIAL = "IMU2_radial"     # the radial IMU of the rear right wheel
ODOMETER_HUB = "IMU2"      # wheel speed for the ODO/INS baseline
INCREMENTS = [100.0, 50.0]  # drift-rate increments l [m]
ALIGNMENTS = [("protocol", "none"), ("yaw", "yaw")]
BEGIN = "<!-- wid_results.py: begin -->"
END = "<!-- wid_results.py: end -->"




def score(apps, ds, alignment, increment):
    out = os.path.join(ds, "score_%s_%g.json" % (alignment, increment))
    run([os.path.join(apps, "wheelins_score"), "--estimate", os.path.join(ds, "ekf", "traj.txt"),
         "--truth", os.path.join(ds, "truth.txt"), "--config", os.path.join(ds, "config.yaml"),
         "--align", alignment, "--increment", "%g" % increment, "--json", out],
        os.path.join(ds, "score_%s_%g.log" % (alignment, increment)))
    with open(out) as f:
        return json.load(f)


def one(apps, wid, work, trial, imu, odometer=None):
    name = "%s_%s" % (trial, imu)
    ds = os.path.join(work, name)
    cmd = [os.path.join(apps, "wheelins_import_wid"), "--trial", os.path.join(wid, trial),
           "--imu", imu, "--output", ds,
           # Dead reckoning: no `gnss:` section (the import writes one by default,
           # and a config with it is a GNSS-aided run: docs/gnss.md).
           "--gnss_section=false"]
    if odometer:
        cmd += ["--odometer_imu", odometer]
    os.makedirs(ds, exist_ok=True)
    run(cmd, os.path.join(ds, "import.log"))
    # Exit 3: the EKF diverged and recovered, every output written (docs/ekf.md):
    # a finished run, scored, and said.
    if run([os.path.join(apps, "wheelins_run"), "--config", os.path.join(ds, "config.yaml"),
            "--estimator", "ekf", "--output", os.path.join(ds, "ekf")], os.path.join(ds, "run.log"),
           ok=(0, 3)) == 3:
        print("%s: the EKF diverged and recovered (exit 3): %s" % (name, os.path.join(ds, "ekf", "events.csv")),
              file=sys.stderr)
    row = {"trial": trial, "imu": imu}
    for label, mode in ALIGNMENTS:
        for inc in INCREMENTS:
            s = score(apps, ds, mode, inc)
            row["%s_drift%g" % (label, inc)] = s["drift_mean_pct"]
            row["%s_final" % label] = s["horizontal_final_pct"]
            row["%s_yaw" % label] = s["align_yaw_deg"]
            row["distance"] = s["distance_m"]
    return row


def kind(imu):
    if imu == "CAR":
        return "ODO/INS (CAR + %s speed)" % ODOMETER_HUB
    if imu.endswith("_radial"):
        return "Wheel-IMU, radial"
    return "Wheel-IMU, rear hub" if imu in REAR else "Wheel-IMU, front (steered) hub"


def table(rows):
    head = ("| trial | IMU | run | distance [m] | protocol drift l=100 / 50 m [%] | protocol final [%] "
            "| yaw fit [deg] | yaw-fit drift l=100 / 50 m [%] | yaw-fit final [%] |")
    lines = [head, "|" + "---|" * 9]
    order = {k: i for i, k in enumerate(HUBS[1::2] + HUBS[0::2] + [RADIAL, "CAR"])}
    for r in sorted(rows, key=lambda r: (order[r["imu"]], r["trial"])):
        lines.append("| %s | %s | %s | %.0f | %.2f / %.2f | %.2f | %+.2f | %.2f / %.2f | %.2f |" % (
            r["trial"], r["imu"], kind(r["imu"]), r["distance"], r["protocol_drift100"],
            r["protocol_drift50"], r["protocol_final"], r["yaw_yaw"], r["yaw_drift100"],
            r["yaw_drift50"], r["yaw_final"]))
    lines.append("")

    def med(sel, key):
        v = [r[key] for r in rows if sel(r)]
        return statistics.median(v), statistics.mean(v), max(v)

    groups = [("rear hubs (IMU2, IMU4)", lambda r: r["imu"] in REAR),
              ("front hubs (IMU1, IMU3)", lambda r: r["imu"] in {"IMU1", "IMU3"}),
              ("radial (%s)" % RADIAL, lambda r: r["imu"] == RADIAL),
              ("ODO/INS (CAR)", lambda r: r["imu"] == "CAR")]
    lines.append("| group | final [%] protocol: median / mean / max | final [%] yaw fit: median / mean / max "
                 "| drift l=100 m yaw fit: median |")
    lines.append("|---|---|---|---|")
    for g, sel in groups:
        p = med(sel, "protocol_final")
        y = med(sel, "yaw_final")
        d = med(sel, "yaw_drift100")
        lines.append("| %s | %.2f / %.2f / %.2f | %.2f / %.2f / %.2f | %.2f |" % (g, *p, *y, d[0]))
    return "\n".join(lines) + "\n"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    src = os.path.dirname(here)
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_wid_args(ap, src, "/tmp/wid_ds")
    ap.add_argument("--update-doc", action="store_true", help="write the table into docs/wid.md")
    a = ap.parse_args()
    apps = wid_apps(a, "wid_results.py")
    if apps is None:
        return 0
    rows = []
    for trial in TRIALS:
        for imu in HUBS + [RADIAL]:
            rows.append(one(apps, a.wid, a.work, trial, imu))
            print("%s %s done" % (trial, imu), file=sys.stderr)
        rows.append(one(apps, a.wid, a.work, trial, "CAR", ODOMETER_HUB))
        print("%s CAR done" % trial, file=sys.stderr)
    t = table(rows)
    print(t)
    with open(os.path.join(a.work, "wid_results.json"), "w") as f:
        json.dump(rows, f, indent=1)
    if a.update_doc:
        write_doc_block(os.path.join(src, "docs", "wid.md"), BEGIN, END, t, "wid_results.py")
    return 0


def add_wid_args(ap, src, work):
    """--build, --wid, --work of the WID scripts."""
    ap.add_argument("--build", default=os.environ.get("BUILD_DIR", os.path.join(src, "build")),
                    help="build folder holding apps/ (default $BUILD_DIR or build)")
    ap.add_argument("--wid", default=os.environ.get("WHEELINS_WID_DIR",
                                                    os.path.join(src, "..", "shared", "data", "wid")))
    ap.add_argument("--work", default=work, help="scratch folder for datasets and runs")


def wid_apps(a, tool):
    """The apps folder of --build; None (SKIPPED printed) without the WID recordings."""
    if not os.path.isdir(a.wid):
        print("%s: SKIPPED: WID recordings not found at %s (see docs/wid.md "
              "'Where to get the data'; set WHEELINS_WID_DIR)" % (tool, a.wid))
        return None
    apps = os.path.join(a.build, "apps")
    for p in ["wheelins_import_wid", "wheelins_run", "wheelins_score"]:
        if not os.access(os.path.join(apps, p), os.X_OK):
            sys.exit("%s: %s not built in %s (cmake --build %s --target %s)" % (tool, p, apps, a.build, p))
    return apps


def write_doc_block(doc, begin, end, text, tool):
    """Replaces what lies between the marker lines begin and end of doc by text."""
    content = open(doc).read()
    if begin not in content or end not in content:
        sys.exit("%s: %s lacks the markers %s / %s" % (tool, doc, begin, end))
    pre, rest = content.split(begin, 1)
    post = rest.split(end, 1)[1]
    open(doc, "w").write(pre + begin + "\n" + text + end + post)
    print("%s: tables written into %s" % (tool, doc), file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
