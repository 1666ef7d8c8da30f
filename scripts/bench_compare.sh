#!/bin/bash
# Runs the EKF and smoother benchmark set of one build, for before/after
# speed comparisons (e.g. a refactor against its base commit, run back to
# back in one sitting on an otherwise idle machine), and compares two result
# folders.
#
#   scripts/bench_compare.sh [options] BUILD_DIR OUT_DIR    run the set, results into OUT_DIR
#   scripts/bench_compare.sh --compare OUT_A OUT_B          table of B against A (mean, % change)
#
# The set (each with --benchmark_repetitions=N --benchmark_report_aggregates_only=true):
#   bench_ekf.txt             bench_ekf, every benchmark (BM_Predict, BM_Filter/*,
#                             BM_FilterWithOutputs/*, BM_RunFromFile/{robot_track1,car_track3})
#   bench_smoother_preint.txt bench_smoother --benchmark_filter=Preint
#   bench_smoother_batch.txt  bench_smoother --benchmark_filter=Batch (car-track3, whole run)
#   bench_smoother_window.txt bench_smoother --benchmark_filter=SlidingWindow (car-track3,
#                             threads/covariance 1/1, 1/0, 2/1)
#   bench_calibrate.txt       bench_calibrate (only with --calibrate)
# Each also as bench_*.json (--benchmark_out), which --compare reads; env.txt
# records the commit, build type, machine, and for each program its wall and
# CPU time and the CPU the other processes of the machine used meanwhile (the
# figure to judge a run by: 0.0x cores is an idle machine).
# A build whose smoother benchmarks are separate programs (bench_smoother_batch,
# bench_smoother_window, bench_smoother_preint) is run the same way.
#
# The file-to-files benchmarks (BM_RunFromFile, BM_BatchCarTrack3 and the
# window's default dataset) read <source dir>/data/generated/<route> (the source
# dir compiled in as WHEELINS_SOURCE_DIR; a git worktree has no data/generated:
# link it, `ln -s /work/main/data/generated <worktree>/data/generated`). The
# script checks the routes exist there and that they are the same files as
# --data (default /work/main/data/generated), so two builds read the same data;
# WHEELINS_BENCH_CONFIG (the window) is set to --data's car-track3.
#
# Options:
#   --repetitions N    repetitions of each benchmark (default 5)
#   --wait-idle PCT    before each program wait (up to 30 min) until the machine's
#                      CPU use over 10 s (all cores, /proc/stat) is below PCT %
#                      (e.g. 5); default: no wait, a warning above 10 %
#   --nice N           run the benchmarks under nice -n N (negative needs root)
#   --only LIST        comma list of ekf,preint,batch,window,calibrate (default
#                      ekf,preint,batch,window)
#   --calibrate        add bench_calibrate to the set
#   --data DIR         the generated datasets (default /work/main/data/generated)
#
# Example (afcfaca, then a new build, back to back):
#   scripts/bench_compare.sh --wait-idle 5 /work/wt/afcfaca/build /tmp/bench/afcfaca
#   scripts/bench_compare.sh --wait-idle 5 build/new /tmp/bench/new
#   scripts/bench_compare.sh --compare /tmp/bench/afcfaca /tmp/bench/new
set -euo pipefail

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 2; }

compare() {
  local a=$1 b=$2
  /usr/bin/python3 - "$a" "$b" <<'EOF'
import glob, json, os, sys
a, b = sys.argv[1], sys.argv[2]
def load(d):
    out = {}
    for f in sorted(glob.glob(os.path.join(d, "bench_*.json"))):
        try:
            data = json.load(open(f))
        except ValueError:
            continue
        for r in data.get("benchmarks", []):
            if r.get("run_type") == "aggregate":
                key = r.get("run_name", r["name"])
                out.setdefault(key, {})[r["aggregate_name"]] = r
            elif r.get("run_type") == "iteration" or "run_type" not in r:
                out.setdefault(r.get("run_name", r["name"]), {}).setdefault("mean", r)
    return out
A, B = load(a), load(b)
if not A or not B:
    sys.exit("no bench_*.json in %s" % (a if not A else b))
print("%-50s %11s %11s %8s %8s %7s %7s  %s" % ("benchmark", "mean A", "mean B", "mean", "median",
                                              "cv A", "cv B", "unit, time"))
worst = 0.0
for name in sorted(set(A) | set(B)):
    if name not in A or name not in B:
        print("%-50s only in %s" % (name, "A" if name in A else "B"))
        continue
    if "mean" not in A[name] or "mean" not in B[name]:
        continue
    # wall time for UseRealTime benchmarks (.../real_time), CPU time otherwise
    field = "real_time" if name.endswith("real_time") else "cpu_time"
    def change(agg):
        x, y = A[name].get(agg), B[name].get(agg)
        return y[field] / x[field] - 1.0 if x and y and x[field] else float("nan")
    def cv(x):
        c = x.get("cv")
        return "%6.2f%%" % (100.0 * c[field]) if c else "      -"
    rel = change("mean")
    worst = max(worst, rel)
    print("%-50s %11.4g %11.4g %+7.2f%% %+7.2f%% %7s %7s  %s, %s" % (
        name[:50], A[name]["mean"][field], B[name]["mean"][field], 100.0 * rel,
        100.0 * change("median"), cv(A[name]), cv(B[name]),
        A[name]["mean"].get("time_unit", "?"), field))
print("\nlargest slow-down of a mean, B against A: %+.2f %% (A = %s, B = %s)" % (100.0 * worst, a, b))
EOF
}

reps=5 wait_idle="" nice_n="" only="ekf,preint,batch,window" data=/work/main/data/generated
while [[ $# -gt 0 ]]; do
  case $1 in
    --compare) [[ $# -eq 3 ]] || usage; compare "$2" "$3"; exit 0 ;;
    --repetitions) reps=$2; shift 2 ;;
    --wait-idle) wait_idle=$2; shift 2 ;;
    --nice) nice_n=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --calibrate) only="$only,calibrate"; shift ;;
    --data) data=$2; shift 2 ;;
    -h|--help) usage ;;
    -*) echo "unknown option $1" >&2; usage ;;
    *) break ;;
  esac
done
[[ $# -eq 2 ]] || usage
build=$(realpath "$1") out=$2
[[ -f $build/CMakeCache.txt ]] || { echo "$build: no CMakeCache.txt (not a build dir)" >&2; exit 2; }
mkdir -p "$out"
out=$(realpath "$out")

cache() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt" | head -1; }
src=$(cache wheelins_SOURCE_DIR)
[[ -n $src ]] || src=$(cache CMAKE_HOME_DIRECTORY)
build_type=$(cache CMAKE_BUILD_TYPE)
[[ $build_type == Release ]] || echo "warning: CMAKE_BUILD_TYPE is '$build_type', not Release" >&2

# The datasets the compiled-in source dir points at must be --data's files.
for route in robot-track1 car-track3; do
  cfg=$src/data/generated/$route/wheel_imu.yaml
  if [[ ! -f $cfg ]]; then
    echo "error: $cfg missing: BM_RunFromFile/BM_BatchCarTrack3 would be skipped." >&2
    echo "  link the data: ln -s $data $src/data/generated" >&2
    exit 1
  fi
  for f in wheel_imu.yaml wheel_imu.bin; do
    if ! cmp -s "$src/data/generated/$route/$f" "$data/$route/$f"; then
      echo "error: $src/data/generated/$route/$f differs from $data/$route/$f" >&2
      exit 1
    fi
  done
done
export WHEELINS_BENCH_CONFIG=$data/car-track3/wheel_imu.yaml

load1() { cut -d' ' -f1 /proc/loadavg; }
hz=$(getconf CLK_TCK)
# busy and total jiffies of all CPUs (user nice system irq softirq steal; + idle iowait)
jiffies() { awk '/^cpu /{print $2+$3+$4+$7+$8+$9, $2+$3+$4+$5+$6+$7+$8+$9; exit}' /proc/stat; }
# CPU use of the whole machine over $1 s, in % of all cores
busy_pct() {
  local a b
  a=($(jiffies)); sleep "$1"; b=($(jiffies))
  awk -v b="$((b[0] - a[0]))" -v t="$((b[1] - a[1]))" 'BEGIN{printf "%.1f", (t > 0 ? 100 * b / t : 0)}'
}
wait_for_idle() {
  local pct waited=0
  if [[ -z $wait_idle ]]; then
    pct=$(busy_pct 3)
    awk -v p="$pct" 'BEGIN{exit !(p > 10)}' && echo "warning: machine CPU use ${pct} % (not idle)" >&2
    return 0
  fi
  while pct=$(busy_pct 10); awk -v p="$pct" -v t="$wait_idle" 'BEGIN{exit !(p >= t)}'; do
    if (( waited >= 1800 )); then
      echo "warning: still busy (${pct} % CPU) after 30 min, running anyway" | tee -a "$env_file" >&2
      return 0
    fi
    (( waited % 120 == 0 )) && echo "$(date +%T) waiting for CPU use < ${wait_idle} % (now ${pct} %, load $(load1))..." >&2
    waited=$((waited + 10))
  done
  return 0
}

env_file=$out/env.txt
{
  echo "# bench_compare.sh $(date -u +%FT%TZ)"
  echo "build: $build ($build_type)"
  echo "source: $src"
  echo "commit: $(git -C "$src" rev-parse HEAD 2>/dev/null || echo '?')$(git -C "$src" diff --quiet HEAD -- 2>/dev/null || echo ' (working tree modified)')"
  echo "data: $data ($(realpath "$src/data/generated"))"
  echo "WHEELINS_BENCH_CONFIG=$WHEELINS_BENCH_CONFIG"
  echo "repetitions: $reps; nice: ${nice_n:-none}"
  echo "cpu: $(nproc) x $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1)"
  echo "load at start: $(cut -d' ' -f1-3 /proc/loadavg)"
} > "$env_file"

# run NAME PROGRAM [ARGS...]: one program of the set into OUT/NAME.{txt,json}
run() {
  local name=$1 prog=$2; shift 2
  if [[ ! -x $prog ]]; then
    echo "warning: $prog not built, $name skipped" | tee -a "$env_file" >&2
    return 0
  fi
  wait_for_idle
  local before t0 t1 j0 j1 own
  before=$(cut -d' ' -f1-3 /proc/loadavg); t0=$(date +%s.%N); j0=($(jiffies))
  echo "== $(date +%T) $name: $prog $*" >&2
  /usr/bin/time -f '%U %S' -o "$out/$name.cpu" ${nice_n:+nice -n "$nice_n"} "$prog" "$@" \
    --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true \
    --benchmark_out="$out/$name.json" --benchmark_out_format=json > "$out/$name.txt" 2> "$out/$name.stderr"
  t1=$(date +%s.%N); j1=($(jiffies))
  own=$(awk '{print $1 + $2}' "$out/$name.cpu"); rm -f "$out/$name.cpu"
  [[ -s $out/$name.stderr ]] || rm -f "$out/$name.stderr"
  # Other processes' CPU during the run: the machine's busy time minus the program's own.
  awk -v w="$(awk -v a="$t0" -v b="$t1" 'BEGIN{print b - a}')" -v busy="$(( j1[0] - j0[0] ))" \
      -v hz="$hz" -v own="$own" -v n="$name" -v lb="$before" -v la="$(cut -d' ' -f1-3 /proc/loadavg)" \
      'BEGIN{o = busy / hz - own; if (o < 0) o = 0;
             printf "%s: %.0f s wall, own CPU %.1f s, other processes %.1f CPU-s (%.2f cores on average); load before [%s] after [%s]\n",
                    n, w, own, o, o / w, lb, la}' >> "$env_file"
  tail -1 "$env_file" >&2
  cat "$out/$name.txt"
}

# A smoother part: its own program if the build has one, else bench_smoother's filter.
smoother_part() {
  local part=$1 filter=$2
  if [[ -x $build/benchmarks/bench_smoother_$part ]]; then
    run "bench_smoother_$part" "$build/benchmarks/bench_smoother_$part"
  else
    run "bench_smoother_$part" "$build/benchmarks/bench_smoother" --benchmark_filter="$filter"
  fi
}

IFS=, read -ra parts <<< "$only"
for p in "${parts[@]}"; do
  case $p in
    ekf) run bench_ekf "$build/benchmarks/bench_ekf" ;;
    preint) smoother_part preint Preint ;;
    batch) smoother_part batch Batch ;;
    window) smoother_part window SlidingWindow ;;
    calibrate) run bench_calibrate "$build/benchmarks/bench_calibrate" ;;
    *) echo "unknown part $p" >&2; exit 2 ;;
  esac
done
echo "load at end: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$env_file"
echo "results: $out (env.txt, bench_*.txt, bench_*.json)" >&2
