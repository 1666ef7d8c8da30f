#!/usr/bin/python3
"""Compare two trees of wheelins_run output folders, file by file.

    scripts/compare_runs.py BEFORE_DIR AFTER_DIR [--tolerance 1e-6]
        [--group-tolerance GROUP=TOL ...] [--exact GLOB ...] [--ignore GLOB ...]
        [--summary-diff-ok] [--max-diff-lines N] [--quiet]

BEFORE_DIR and AFTER_DIR are either two output folders (wheelins_run
--output DIR) or two trees holding output folders at the same relative
paths (e.g. <dataset>/<estimator>). An output folder is a directory with a
summary.txt or a .wheelins.lock; files outside output folders (logs, timing
tables, benchmark results) are not compared, only counted.

For every file of an output folder (the union of both sides):
  - timing.txt (wall clock) and .wheelins.lock (the writer's pid) are ignored,
    and so is anything matching --ignore (fnmatch on the relative path);
  - a file present on one side only is a failure;
  - byte-identical files pass;
  - trajectory text files (traj.txt, vehicle.txt, traj_smoothed.txt,
    vehicle_smoothed.txt, *_tum.txt, std.txt, imuerror.txt: whitespace-separated
    numeric columns, '#' comment lines) are parsed and compared column group by
    column group (time [s], position [m], velocity [m/s], attitude [deg],
    quaternion, the std and IMU-error groups): the maximum absolute difference
    of each group, the time of the row where it occurs, and whether it is
    within the tolerance (--tolerance for every group, in the group's own
    unit; --group-tolerance overrides one group, e.g. sg=1e-4). Attitude
    differences are wrapped to [-180, 180) deg. A different row count, column
    count or comment header is a failure;
  - summary.txt: compared after normalising the output folder's path (it
    differs between runs) and masking the wall-clock figures (run time, solve,
    marginalization, covariance and std times; samples/s); any remaining
    difference is printed as a unified diff and is a failure (unless
    --summary-diff-ok, which prints it only);
  - *.json (scores.json, ...): compared after the same path normalisation;
    otherwise numeric leaves are compared with --tolerance, and the keys
    whose values differ more (or that one side lacks) are listed;
  - any other file must be byte-identical (a text file's diff is printed).

--exact GLOB (fnmatch on the path relative to BEFORE_DIR, e.g. '*/ekf*/*'):
files that must be byte-identical whatever the tolerance (summary.txt: after
the normalisation above).

Exit status: 0 when every compared file is byte-identical or within the
tolerance, 1 otherwise, 2 on a usage error.
"""

import argparse
import difflib
import fnmatch
import json
import math
import os
import re
import sys
import warnings

import numpy as np

DEFAULT_IGNORE = ["timing.txt", ".wheelins.lock"]
OUTPUT_FOLDER_MARKERS = ("summary.txt", ".wheelins.lock")

# Column groups: (name, unit, number of columns, is an angle in deg).
TRAJ_GROUPS = [("t", "s", 1, False), ("position", "m", 3, False),
               ("velocity", "m/s", 3, False), ("attitude", "deg", 3, True)]
TUM_GROUPS = [("t", "s", 1, False), ("position", "m", 3, False),
              ("quaternion", "-", 4, False)]
STD_GROUPS = [("t", "s", 1, False), ("std dr", "m", 3, False), ("std dv", "m/s", 3, False),
              ("std phi", "deg", 3, False), ("std bg", "deg/h", 3, False),
              ("std ba", "mGal", 3, False), ("std sg", "ppm", 3, False),
              ("std sa", "ppm", 3, False)]
IMUERROR_GROUPS = [("t", "s", 1, False), ("bg", "deg/h", 3, False), ("ba", "mGal", 3, False),
                   ("sg", "ppm", 3, False), ("sa", "ppm", 3, False)]


def column_groups(name):
    """The column groups of a trajectory-like file, or None for other files."""
    if name.endswith("_tum.txt"):
        return TUM_GROUPS
    if re.fullmatch(r"(traj|vehicle)(_smoothed)?\.txt", name):
        return TRAJ_GROUPS
    if re.fullmatch(r"std(_smoothed)?\.txt", name):
        return STD_GROUPS
    if re.fullmatch(r"imuerror(_smoothed)?\.txt", name):
        return IMUERROR_GROUPS
    return None


def fit_groups(groups, ncols):
    """(name, unit, first column, last column + 1, is angle), fitted to ncols columns."""
    out, c = [], 0
    for name, unit, n, angle in groups:
        if c >= ncols:
            break
        out.append((name, unit, c, min(c + n, ncols), angle))
        c += n
    if c < ncols:
        out.append(("columns %d-%d" % (c + 1, ncols), "?", c, ncols, False))
    return out


# ---------------------------------------------------------------- reading

def same_bytes(a, b):
    if os.path.getsize(a) != os.path.getsize(b):
        return False
    with open(a, "rb") as fa, open(b, "rb") as fb:
        while True:
            x, y = fa.read(1 << 20), fb.read(1 << 20)
            if x != y:
                return False
            if not x:
                return True


def read_text(path):
    with open(path, "r", encoding="utf-8", errors="replace") as f:
        return f.read()


class TableError(Exception):
    pass


def read_table(path):
    """(comment lines, data as a 2-D float array) of a numeric text file."""
    comments, data_lines = [], []
    for line in read_text(path).splitlines():
        s = line.strip()
        if not s:
            continue
        (comments if s.startswith("#") else data_lines).append(s)
    if not data_lines:
        return comments, np.zeros((0, 0))
    ncols = len(data_lines[0].split())
    arr = None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            arr = np.fromstring("\n".join(data_lines), sep=" ")
        except (ValueError, DeprecationWarning):
            arr = None
    if arr is None or arr.size != ncols * len(data_lines):
        for i, s in enumerate(data_lines):  # locate the bad line
            fields = s.split()
            if len(fields) != ncols:
                raise TableError("%s: data line %d has %d columns, the first has %d"
                                 % (path, i + 1, len(fields), ncols))
            try:
                [float(v) for v in fields]
            except ValueError:
                raise TableError("%s: data line %d is not numeric: %r" % (path, i + 1, s[:80]))
        raise TableError("%s: could not be parsed as a numeric table" % path)
    return comments, arr.reshape(len(data_lines), ncols)


# ---------------------------------------------------------------- normalising

# Wall-clock figures of wheelins_run's summary.txt (before they moved to
# timing.txt): lines whose decimal numbers are all timings, and single fields.
WALL_CLOCK_LINES = re.compile(
    r"^\s*(run time|solver time \[s\]|solve time|solve time split|marginalization time|"
    r"covariance time|std time \[s\]|covariance time \[s\]|solve time \[s\]):")
DECIMAL = re.compile(r"(?<![\w.])\d+\.\d+(e[-+]?\d+)?")
WALL_CLOCK_FIELDS = [
    (re.compile(r"\(\d+ IMU samples/s"), "(<wall> IMU samples/s"),
    (re.compile(r"^(\s*std: .*)\((\d+\.\d+) s\)"), r"\1(<wall> s)"),
]


def path_spellings(root, rel):
    """Spellings of an output folder's path that a run may have written."""
    folder = os.path.normpath(os.path.join(root, rel))
    spellings = {os.path.abspath(folder), os.path.realpath(folder)}
    if rel not in ("", "."):
        spellings.add(folder)
    return sorted((s for s in spellings if s not in ("", ".", "/")), key=len, reverse=True)


def normalise_paths(text, root, rel):
    for s in path_spellings(root, rel):
        text = re.sub(re.escape(s) + r"(?=/|\s|$|\")", "<OUT>", text)
    if rel not in ("", "."):  # a relative --output spelled differently
        text = re.sub(r"(?<![\w<>/])[^\s\"]*?" + re.escape(os.path.normpath(rel)) + r"(?=/)",
                      "<OUT>", text)
    return text


def mask_wall_clock(text):
    out = []
    for line in text.splitlines():
        if WALL_CLOCK_LINES.match(line):
            line = DECIMAL.sub("<wall>", line)
            line = re.sub(r"\(\d+ IMU samples/s", "(<wall> IMU samples/s", line)
        else:
            for pattern, repl in WALL_CLOCK_FIELDS:
                line = pattern.sub(repl, line)
        out.append(line)
    return out


# ---------------------------------------------------------------- comparing

class Result:
    def __init__(self, rel, status, ok, details=None):
        self.rel, self.status, self.ok, self.details = rel, status, ok, details or []


def tolerance_of(group, args):
    key = group.lower().replace("std ", "std_")
    for k in (group, key):
        if k in args.group_tolerance:
            return args.group_tolerance[k]
    return args.tolerance


def within(a, b, diff, tol):
    """Elementwise |a - b| <= tol, with the slack of parsing decimal text."""
    slack = tol * 1e-9 + 4.0 * np.finfo(float).eps * np.maximum(np.abs(a), np.abs(b))
    return (diff <= tol + slack) | (np.isnan(a) & np.isnan(b))


def compare_table(rel, pa, pb, groups, args, exact):
    try:
        ca, a = read_table(pa)
        cb, b = read_table(pb)
    except TableError as e:
        return Result(rel, "DIFFERS (unparsable: %s)" % e, False)
    details, ok = [], True
    if ca != cb:
        ok = False
        details.append("comment lines differ:")
        details += ["  " + l for l in difflib.unified_diff(ca, cb, "before", "after", lineterm="")]
    if a.shape != b.shape:
        return Result(rel, "DIFFERS (shape %s rows x cols before, %s after)"
                      % ("x".join(map(str, a.shape)), "x".join(map(str, b.shape))), False, details)
    if a.size == 0:
        return Result(rel, "identical values (no data)" if ok else "DIFFERS", ok, details)
    diff = np.abs(a - b)
    rows_differing = int(np.count_nonzero((diff > 0).any(axis=1)))
    worst = []
    for name, unit, c0, c1, angle in fit_groups(groups, a.shape[1]):
        d = diff[:, c0:c1].copy()
        if angle:
            d = np.abs(np.mod(a[:, c0:c1] - b[:, c0:c1] + 180.0, 360.0) - 180.0)
        d[np.isnan(a[:, c0:c1]) & np.isnan(b[:, c0:c1])] = 0.0
        d[np.isnan(d)] = np.inf
        tol = tolerance_of(name, args)
        good = bool(within(a[:, c0:c1], b[:, c0:c1], d, tol).all())
        m = float(d.max())
        r, c = np.unravel_index(int(np.argmax(d)), d.shape)
        where = (" at t = %.6f (row %d, column %d)" % (a[r, 0], r + 1, c0 + c + 1)) if m > 0 else ""
        verdict = "ok" if good else "OVER %g" % tol
        details.append("%-14s max |diff| %.3e %-6s%s  %s" % (name, m, unit, where, verdict))
        ok &= good
        worst.append((name, m, unit))
    if exact:
        ok = False
        details.append("(must be byte-identical: --exact)")
    summary = ", ".join("%s %.1e %s" % (n, m, u) for n, m, u in worst if n != "t" and m > 0)
    head = ("WITHIN tolerance" if ok else "DIFFERS") + " (%d of %d rows differ; %s)" % (
        rows_differing, a.shape[0], summary or "no difference beyond number formatting or a 360-deg wrap")
    return Result(rel, head, ok, details)


def diff_lines(la, lb, rel, args):
    d = list(difflib.unified_diff(la, lb, "BEFORE/" + rel, "AFTER/" + rel, lineterm=""))
    if len(d) > args.max_diff_lines:
        d = d[:args.max_diff_lines] + ["... (%d more diff lines)" % (len(d) - args.max_diff_lines)]
    return d


def compare_summary(rel, pa, pb, args, rel_dir, exact):
    la = mask_wall_clock(normalise_paths(read_text(pa), args.before, rel_dir))
    lb = mask_wall_clock(normalise_paths(read_text(pb), args.after, rel_dir))
    if la == lb:
        return Result(rel, "identical after normalising (output folder, wall-clock figures)", True)
    ok = args.summary_diff_ok and not exact
    return Result(rel, "DIFFERS (diff printed%s)" % (", not counted: --summary-diff-ok" if ok else ""),
                  ok, diff_lines(la, lb, rel, args))


def flatten(obj, prefix=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from flatten(v, "%s.%s" % (prefix, k) if prefix else str(k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from flatten(v, "%s[%d]" % (prefix, i))
    else:
        yield prefix, obj


def compare_json(rel, pa, pb, args, rel_dir, exact):
    ta = normalise_paths(read_text(pa), args.before, rel_dir)
    tb = normalise_paths(read_text(pb), args.after, rel_dir)
    if ta == tb:
        return Result(rel, "identical after normalising the output folder", True)
    try:
        fa, fb = dict(flatten(json.loads(ta))), dict(flatten(json.loads(tb)))
    except ValueError as e:
        return Result(rel, "DIFFERS (not JSON: %s)" % e, False,
                      diff_lines(ta.splitlines(), tb.splitlines(), rel, args))
    details, ok, max_num = [], not exact, 0.0
    for k in sorted(set(fa) | set(fb)):
        if k not in fb or k not in fa:
            details.append("%s: only %s" % (k, "before" if k in fa else "after"))
            ok = False
            continue
        va, vb = fa[k], fb[k]
        num = (isinstance(va, (int, float)) and isinstance(vb, (int, float))
               and not isinstance(va, bool) and not isinstance(vb, bool))
        if num:
            d = abs(float(va) - float(vb))
            if math.isnan(d):
                d = 0.0 if (math.isnan(float(va)) and math.isnan(float(vb))) else math.inf
            max_num = max(max_num, d)
            if d > 0:
                good = bool(within(np.float64(va), np.float64(vb), np.float64(d), args.tolerance))
                if not good:
                    ok = False
                    details.append("%s: %r -> %r (|diff| %.3e)" % (k, va, vb, d))
        elif va != vb:
            ok = False
            details.append("%s: %r -> %r" % (k, va, vb))
    if len(details) > args.max_diff_lines:
        details = details[:args.max_diff_lines] + ["... (%d more)" % (len(details) - args.max_diff_lines)]
    if exact:
        details.append("(must be byte-identical: --exact)")
    head = ("WITHIN tolerance" if ok else "DIFFERS") + " (max numeric |diff| %.3e)" % max_num
    return Result(rel, head, ok, details)


def compare_other(rel, pa, pb, args):
    try:
        la = open(pa, encoding="utf-8").read().splitlines()
        lb = open(pb, encoding="utf-8").read().splitlines()
    except UnicodeDecodeError:
        return Result(rel, "DIFFERS (binary)", False)
    return Result(rel, "DIFFERS", False, diff_lines(la, lb, rel, args))


def compare_file(rel, rel_dir, args):
    pa, pb = os.path.join(args.before, rel), os.path.join(args.after, rel)
    exact = any(fnmatch.fnmatch(rel, g) for g in args.exact)
    if same_bytes(pa, pb):
        return Result(rel, "identical", True)
    name = os.path.basename(rel)
    if name == "summary.txt":
        return compare_summary(rel, pa, pb, args, rel_dir, exact)
    groups = column_groups(name)
    if groups is not None:
        return compare_table(rel, pa, pb, groups, args, exact)
    if name.endswith(".json"):
        return compare_json(rel, pa, pb, args, rel_dir, exact)
    return compare_other(rel, pa, pb, args)


# ---------------------------------------------------------------- walking

def output_folders(root):
    """Relative paths of the output folders under root ('.' for root itself), and
    the number of files outside them."""
    folders, files = set(), []
    for d, dirs, names in os.walk(root):
        rel = os.path.normpath(os.path.relpath(d, root))
        if any(m in names for m in OUTPUT_FOLDER_MARKERS):
            folders.add(rel)
        files += [(rel, n) for n in names]

    def inside(rel):
        while True:
            if rel in folders:
                return True
            if rel in (".", ""):
                return False
            rel = os.path.dirname(rel) or "."

    return sorted(folders), sum(not inside(rel) for rel, _ in files)


def folder_files(root, rel_dir):
    out = []
    base = os.path.join(root, rel_dir)
    for d, dirs, files in os.walk(base):
        dirs.sort()
        # a nested output folder is compared on its own
        dirs[:] = [x for x in dirs
                   if not any(os.path.exists(os.path.join(d, x, m)) for m in OUTPUT_FOLDER_MARKERS)]
        for f in files:
            out.append(os.path.normpath(os.path.relpath(os.path.join(d, f), root)))
    return out


def parse_args(argv):
    p = argparse.ArgumentParser(
        description="Compare two trees of wheelins_run output folders file by file.",
        epilog=__doc__.split("\n\n", 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("before", metavar="BEFORE_DIR")
    p.add_argument("after", metavar="AFTER_DIR")
    p.add_argument("--tolerance", type=float, default=1e-6,
                   help="max |diff| of a numeric column, in its own unit (default 1e-6)")
    p.add_argument("--group-tolerance", action="append", default=[], metavar="GROUP=TOL",
                   help="tolerance of one column group (t, position, velocity, attitude, "
                        "quaternion, std_dr ... std_sa, bg, ba, sg, sa); repeatable")
    p.add_argument("--exact", action="append", default=[], metavar="GLOB",
                   help="files (fnmatch on the relative path) that must be byte-identical")
    p.add_argument("--ignore", action="append", default=[], metavar="GLOB",
                   help="files not compared, besides %s" % ", ".join(DEFAULT_IGNORE))
    p.add_argument("--summary-diff-ok", action="store_true",
                   help="print summary.txt differences without counting them as failures")
    p.add_argument("--max-diff-lines", type=int, default=60)
    p.add_argument("--quiet", action="store_true", help="print only what is not identical")
    args = p.parse_args(argv)
    gt = {}
    for item in args.group_tolerance:
        if "=" not in item:
            p.error("--group-tolerance wants GROUP=TOL, got %r" % item)
        k, v = item.split("=", 1)
        gt[k.strip()] = float(v)
    args.group_tolerance = gt
    for d in (args.before, args.after):
        if not os.path.isdir(d):
            p.error("%s is not a directory" % d)
    return args


def main(argv):
    args = parse_args(argv)
    fa, outside_a = output_folders(args.before)
    fb, outside_b = output_folders(args.after)
    if not fa and not fb:
        print("no output folders (a folder with %s) under %s or %s"
              % (" or ".join(OUTPUT_FOLDER_MARKERS), args.before, args.after))
        return 1
    results, ignored = [], 0
    for rel_dir in sorted(set(fa) | set(fb)):
        if rel_dir not in fa or rel_dir not in fb:
            side = "BEFORE" if rel_dir in fa else "AFTER"
            results.append(Result(rel_dir + "/", "output folder ONLY IN %s" % side, False))
            continue
        files_a = set(folder_files(args.before, rel_dir))
        files_b = set(folder_files(args.after, rel_dir))
        for rel in sorted(files_a | files_b):
            name = os.path.basename(rel)
            if name in DEFAULT_IGNORE or any(fnmatch.fnmatch(rel, g) or fnmatch.fnmatch(name, g)
                                             for g in args.ignore):
                ignored += 1
                continue
            if rel not in files_b or rel not in files_a:
                results.append(Result(rel, "ONLY IN %s" % ("BEFORE" if rel in files_a else "AFTER"),
                                      False))
                continue
            results.append(compare_file(rel, rel_dir, args))
    width = max(len(r.rel) for r in results) if results else 10
    for r in results:
        if args.quiet and r.status == "identical":
            continue
        print("%-*s  %s%s" % (width, r.rel, "" if r.ok else "[FAIL] ", r.status))
        for line in r.details:
            print("    " + line)
    n_fail = sum(not r.ok for r in results)
    n_ident = sum(r.status == "identical" for r in results)
    print("\n%d files compared in %d output folders: %d byte-identical, %d other passes, %d failing; "
          "%d ignored (%s%s); %d/%d files outside output folders not compared; tolerance %g%s"
          % (len(results), len(set(fa) & set(fb)), n_ident, len(results) - n_ident - n_fail, n_fail,
             ignored, ", ".join(DEFAULT_IGNORE), "".join(", " + g for g in args.ignore),
             outside_a, outside_b, args.tolerance,
             "".join(", %s=%g" % kv for kv in sorted(args.group_tolerance.items()))))
    print("RESULT: %s" % ("PASS" if n_fail == 0 else "FAIL"))
    return 0 if n_fail == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
