"""The comparison manifest (docs/workflow.md): reading, checking, expanding into jobs.

A manifest is a YAML file with the sections
  output     the output folder (default out/compare; --config out=DIR wins)
  datasets   name -> {simulate: data/<name>/simulation.yaml, seeds: [..]}
                  or {bundled: <name>, seeds: [..]} (= data/<name>/simulation.yaml)
                  or {configs: {wheel: run.yaml, body: run.yaml, wheel_gnss: .., body_gnss: ..},
                      truth: file}
                     (any native or original-layout config, e.g. an imported WID trial)
  estimators name -> {run: <wheelins_run --estimator>, input: wheel|body, gnss: false|true,
                      overrides: {...}, variants: {name: {...overrides}},
                      scores: scores.json, trajectory: vehicle.txt (files of the run's output)}
  metrics    the columns shown in results.md / index.html and plotted as bars
  compare    {reference: "ekf/default", metrics: [...], bootstrap: {resamples, seed}}
             ("ekf/*": each estimator/variant against the EKF's run of the same variant)
  pooled     {reference: ekf, metrics: [...]}: per estimator the mean over all its variants
             and seeds, and its ratio to the reference estimator (compare_stats.pooled;
             optional, e.g. config/outages.yaml: the outage phases pooled)

Each job is one (dataset, estimator, variant, seed). Used by workflow/Snakefile
and by the tests (tests/workflow/), with no Snakemake import.
"""
import argparse
import copy
import os

import yaml

# Keys of the "outages" object of scores.json (evaluation/score.h
# OutageFigures, docs/formats.md "Outage scores"); status.json and
# results.csv have them as outage_<key> (empty for a run without GNSS outages).
OUTAGE_KEYS = ["count", "skipped", "distance_m", "largest_horizontal_rms_m", "largest_horizontal_max_m",
               "end_horizontal_rms_m", "largest_over_distance_pct", "outside_epochs",
               "outside_horizontal_rms_m", "outside_heading_rms_deg"]
OUTAGE_COLUMNS = ["outage_" + k for k in OUTAGE_KEYS]
# Provenance of a run (run_job.py): the project's commit, the SHA-256 of its derived config, the
# cores of the machine that ran it, the threads it was granted.
PROVENANCE_COLUMNS = ["commit", "config_sha256", "cores", "threads"]
# Columns every results.csv has, in this order (tests/workflow/test_results_schema.py).
RESULT_COLUMNS = [
    "dataset", "estimator", "variant", "seed", "status",
    "drift_mean_pct", "drift_std_pct", "heading_rms_deg", "heading_max_deg",
    "final_pct", "horizontal_rms_m", "horizontal_max_m", "distance_m",
] + OUTAGE_COLUMNS + [
    "imu_samples", "wall_s", "samples_per_s", "events_total", "events", "log",
] + PROVENANCE_COLUMNS
# Kinds of run events (wheelins/core/run_events.h), in the order of the
# "events" column ("1 gap, 1 reacquisition").
EVENT_KINDS = ["gap", "divergence", "reacquisition", "restart", "split"]
METRIC_COLUMNS = ["drift_mean_pct", "drift_std_pct", "heading_rms_deg", "heading_max_deg",
                  "final_pct", "horizontal_rms_m", "horizontal_max_m", "distance_m"] + OUTAGE_COLUMNS + [
                  "imu_samples", "wall_s", "samples_per_s"]
DEFAULT_METRICS = ["drift_mean_pct", "drift_std_pct", "heading_rms_deg", "final_pct",
                   "horizontal_rms_m", "wall_s", "samples_per_s"]
DEFAULT_COMPARE_METRICS = ["drift_mean_pct", "final_pct", "heading_rms_deg", "horizontal_rms_m"]
INPUTS = ("wheel", "body")
# Config file a simulated dataset provides for each config kind (docs/datasets.md): the
# input, and with an estimator's `gnss: true` the input's GNSS-aided config.
SIMULATED_CONFIG = {"wheel": "wheel_imu.yaml", "body": "body_imu.yaml",
                    "wheel_gnss": "wheel_imu_gnss.yaml", "body_gnss": "body_imu_gnss.yaml"}
GNSS_SUFFIX = "_gnss"
# wheelins_run --estimator values that read smoother.threads (docs/config.md); the EKF runs on one.
THREADED_RUNS = ("smoother", "batch")
NO_SEED = "na"  # seed wildcard of a dataset given by its configs


class ManifestError(ValueError):
    """A manifest problem, with the file and the key in the message."""


def _err(path, key, what):
    return ManifestError("%s: key %s: %s" % (path, key, what))


def _check_keys(path, key, section, allowed):
    if not isinstance(section, dict):
        raise _err(path, key, "expected a mapping, got %r" % (section,))
    for k in section:
        if k not in allowed:
            raise _err(path, "%s.%s" % (key, k) if key else k,
                       "unknown key (expected one of %s)" % ", ".join(sorted(allowed)))


def _name_ok(path, key, name):
    name = str(name)
    if not name or "/" in name or name.startswith(".") or any(c.isspace() for c in name):
        raise _err(path, key, "name %r must be non-empty, without '/' or spaces" % name)
    return name


def load(path, root):
    """Reads and checks a manifest; relative paths are taken from `root` (the repository)."""
    if not os.path.isfile(path):
        raise ManifestError("%s: manifest not found" % path)
    with open(path) as f:
        try:
            m = yaml.safe_load(f) or {}
        except yaml.YAMLError as e:
            raise ManifestError("%s: YAML syntax error: %s" % (path, e))
    return check(m, path, root)


def check(m, path, root):
    _check_keys(path, "", m, {"output", "datasets", "estimators", "metrics", "compare", "plots", "pooled"})
    out = {"output": str(m.get("output", "out/compare")), "datasets": {}, "estimators": {}}
    for name, d in (m.get("datasets") or {}).items():
        key = "datasets." + _name_ok(path, "datasets", name)
        _check_keys(path, key, d, {"simulate", "bundled", "seeds", "configs", "truth", "sensor_truth"})
        kinds = [k for k in ("simulate", "bundled", "configs") if k in d]
        if len(kinds) != 1:
            raise _err(path, key, "give exactly one of simulate, bundled, configs")
        ds = {"name": name}
        if "configs" in d:
            _check_keys(path, key + ".configs", d["configs"], set(SIMULATED_CONFIG))
            ds["configs"] = {k: os.path.join(root, v) for k, v in d["configs"].items()}
            ds["truth"] = os.path.join(root, d["truth"]) if d.get("truth") else ""
            ds["sensor_truth"] = os.path.join(root, d["sensor_truth"]) if d.get("sensor_truth") else ""
            if "seeds" in d:
                raise _err(path, key + ".seeds", "a dataset given by its configs has no seeds")
            ds["seeds"] = [NO_SEED]
        else:
            definition = (d["simulate"] if "simulate" in d
                          else os.path.join("data", str(d["bundled"]), "simulation.yaml"))
            ds["simulate"] = os.path.join(root, definition)
            if not os.path.isfile(ds["simulate"]):
                raise _err(path, key, "simulation definition %s not found" % ds["simulate"])
            seeds = d.get("seeds")
            if seeds is None:
                with open(ds["simulate"]) as f:
                    seeds = [(yaml.safe_load(f) or {}).get("seed", 1)]
            if not isinstance(seeds, list) or not seeds:
                raise _err(path, key + ".seeds", "expected a non-empty list of integers")
            for s in seeds:
                if not isinstance(s, int) or isinstance(s, bool) or s < 0:
                    raise _err(path, key + ".seeds", "seed %r is not a non-negative integer" % (s,))
            ds["seeds"] = [str(s) for s in seeds]
        out["datasets"][name] = ds
    if not out["datasets"]:
        raise _err(path, "datasets", "no dataset")
    for name, e in (m.get("estimators") or {}).items():
        key = "estimators." + _name_ok(path, "estimators", name)
        _check_keys(path, key, e, {"run", "input", "gnss", "overrides", "variants", "scores", "trajectory"})
        if not isinstance(e.get("gnss", False), bool):
            raise _err(path, key + ".gnss", "expected true or false, got %r" % (e["gnss"],))
        est = {"name": name, "run": str(e.get("run", name)), "input": str(e.get("input", "wheel")),
               "gnss": bool(e.get("gnss", False)),
               "overrides": e.get("overrides") or {},
               "scores": str(e.get("scores", "scores.json")),
               "trajectory": str(e.get("trajectory", "vehicle.txt"))}
        for k in ("scores", "trajectory"):
            _name_ok(path, key + "." + k, est[k])
        if est["input"] not in INPUTS:
            raise _err(path, key + ".input", "expected one of %s, got %r" % (INPUTS, est["input"]))
        if not isinstance(est["overrides"], dict):
            raise _err(path, key + ".overrides", "expected a mapping of config keys")
        variants = e.get("variants") or {"default": {}}
        if not isinstance(variants, dict):
            raise _err(path, key + ".variants", "expected a mapping name -> overrides")
        est["variants"] = {}
        for vname, vo in variants.items():
            vkey = key + ".variants." + _name_ok(path, key + ".variants", vname)
            vo = vo or {}
            if not isinstance(vo, dict):
                raise _err(path, vkey, "expected a mapping of config keys")
            est["variants"][str(vname)] = deep_merge(est["overrides"], vo)
        est["threads"] = {v: _run_threads(path, "%s.variants.%s" % (key, v), est["run"], o)
                          for v, o in est["variants"].items()}
        out["estimators"][name] = est
    if not out["estimators"]:
        raise _err(path, "estimators", "no estimator")
    out["metrics"] = list(m.get("metrics") or DEFAULT_METRICS)
    for k in out["metrics"]:
        if k not in METRIC_COLUMNS:
            raise _err(path, "metrics", "unknown metric %r (one of %s)" % (k, ", ".join(METRIC_COLUMNS)))
    c = m.get("compare") or {}
    _check_keys(path, "compare", c, {"reference", "metrics", "bootstrap"})
    first = next(iter(out["estimators"].values()))
    ref = str(c.get("reference", "%s/%s" % (first["name"], next(iter(first["variants"])))))
    if "/" not in ref:
        ref_est = out["estimators"].get(ref)
        ref = "%s/%s" % (ref, next(iter(ref_est["variants"]))) if ref_est else ref
    r_est, _, r_var = ref.partition("/")
    if r_est not in out["estimators"] or (r_var != "*" and r_var not in out["estimators"][r_est]["variants"]):
        raise _err(path, "compare.reference", "%r is not an estimator/variant of the manifest" % ref)
    b = c.get("bootstrap") or {}
    _check_keys(path, "compare.bootstrap", b, {"resamples", "seed"})
    out["compare"] = {"reference": (r_est, r_var),
                      "metrics": list(c.get("metrics") or DEFAULT_COMPARE_METRICS),
                      "resamples": int(b.get("resamples", 2000)), "seed": int(b.get("seed", 20240101))}
    for k in out["compare"]["metrics"]:
        if k not in METRIC_COLUMNS:
            raise _err(path, "compare.metrics", "unknown metric %r" % k)
    pl = m.get("pooled") or {}
    _check_keys(path, "pooled", pl, {"reference", "metrics"})
    out["pooled"] = None
    if pl:
        ref = str(pl.get("reference", first["name"]))
        if ref not in out["estimators"]:
            raise _err(path, "pooled.reference", "%r is not an estimator of the manifest" % ref)
        metrics = list(pl.get("metrics") or [])
        if not metrics:
            raise _err(path, "pooled.metrics", "expected a non-empty list of metrics")
        for k in metrics:
            if k not in METRIC_COLUMNS:
                raise _err(path, "pooled.metrics", "unknown metric %r" % k)
        out["pooled"] = {"reference": ref, "metrics": metrics}
    p = m.get("plots") or {}
    _check_keys(path, "plots", p, {"bars", "max_points"})
    out["plots"] = {"bars": list(p.get("bars") or ["drift_mean_pct", "final_pct", "heading_rms_deg"]),
                    "max_points": int(p.get("max_points", 3000))}
    return out


def step_args(doc):
    """Command line of a report step (collect, plots, report_html): --manifest, --root, --out.
    Returns (args, checked manifest)."""
    p = argparse.ArgumentParser(description=doc.split("\n")[0])
    p.add_argument("--manifest", required=True, help="the manifest YAML")
    p.add_argument("--root", required=True, help="the repository (relative paths of the manifest)")
    p.add_argument("--out", required=True, help="the output folder")
    a = p.parse_args()
    return a, load(a.manifest, a.root)


def deep_merge(base, over):
    """base with `over` merged in (mappings recursively, everything else replaced)."""
    out = copy.deepcopy(base)
    for k, v in (over or {}).items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def jobs(m):
    """Every (dataset, estimator, variant, seed) of the manifest, as dicts, in manifest order.

    A combination whose dataset lacks the estimator's input (e.g. a WID trial
    without a body config for the ODO/INS baseline) is left out; see skipped()."""
    out = []
    for ds in m["datasets"].values():
        for est in m["estimators"].values():
            if "configs" in ds and config_kind(est) not in ds["configs"]:
                continue
            for variant in est["variants"]:
                for seed in ds["seeds"]:
                    out.append({"dataset": ds["name"], "estimator": est["name"],
                                "variant": variant, "seed": seed})
    return out


def skipped(m):
    """(dataset, estimator) pairs left out of jobs() because the input is missing."""
    return [(ds["name"], est["name"]) for ds in m["datasets"].values()
            for est in m["estimators"].values()
            if "configs" in ds and config_kind(est) not in ds["configs"]]


def config_kind(est):
    """The config an estimator's runs start from: its input (wheel, body), with `gnss: true` the
    input's GNSS-aided one (wheel_gnss, body_gnss; SIMULATED_CONFIG, a configs key)."""
    return est["input"] + (GNSS_SUFFIX if est["gnss"] else "")


def threads(m, estimator, variant):
    """The CPUs one run of estimator/variant uses, the rule's threads (checked by check())."""
    return m["estimators"][estimator]["threads"][variant]


def _run_threads(path, key, run, overrides):
    """The smoothers' `smoother.threads` of a variant's overrides (the covariance Jacobians,
    docs/config.md; default 1); 1 for the EKF, which runs on one."""
    if run not in THREADED_RUNS:
        return 1
    section = overrides.get("smoother")
    n = section.get("threads", 1) if isinstance(section, dict) else 1  # else wheelins_run names the key
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise _err(path, key + ".smoother.threads", "expected a positive integer, got %r" % (n,))
    return n


def job_dir(out, job):
    return os.path.join(out, "runs", job["dataset"], job["estimator"], job["variant"],
                        "seed_" + job["seed"])


def data_dir(out, dataset, seed):
    return os.path.join(out, "data", dataset, "seed_" + seed)


def base_config(m, out, dataset, estimator, seed):
    """The config a job starts from (before its overrides)."""
    ds, est = m["datasets"][dataset], m["estimators"][estimator]
    if "configs" in ds:
        return ds["configs"][config_kind(est)]
    return os.path.join(data_dir(out, dataset, seed), SIMULATED_CONFIG[config_kind(est)])


def sensor_truth(m, out, dataset, seed):
    ds = m["datasets"][dataset]
    if "configs" in ds:
        return ds["sensor_truth"]
    return os.path.join(data_dir(out, dataset, seed), "sensor_truth.yaml")
