# One job per (dataset, estimator, variant, seed): run + scoring (run_job.py).


def run_inputs(wildcards):
    ds = M["datasets"][wildcards.dataset]
    inputs = {"app": APP["run"], "score_app": APP["score"],
              "scripts": [os.path.join(SCRIPTS, f) for f in ("run_job.py", "derive_config.py", "series.py")]}
    if "configs" in ds:
        inputs["config"] = ds["configs"][M["estimators"][wildcards.estimator]["input"]]
    else:
        inputs["data"] = mf.data_dir(OUT, wildcards.dataset, wildcards.seed) + "/generated.ok"
    return inputs


def run_params(wildcards):
    est = M["estimators"][wildcards.estimator]
    return {
        "base": mf.base_config(M, OUT, wildcards.dataset, wildcards.estimator, wildcards.seed),
        "overrides": json.dumps(est["variants"][wildcards.variant], sort_keys=True),
        "estimator": est["run"],
        "scores": est["scores"],
        "trajectory": est["trajectory"],
        "input": est["input"],
        "truth": M["datasets"][wildcards.dataset].get("truth", ""),
        "sensor_truth": mf.sensor_truth(M, OUT, wildcards.dataset, wildcards.seed),
    }


rule run:
    input:
        unpack(run_inputs),
    output:
        OUT + "/runs/{dataset}/{estimator}/{variant}/seed_{seed}/status.json",
    log:
        OUT + "/runs/{dataset}/{estimator}/{variant}/seed_{seed}/run.log",
    params:
        p=run_params,
        max_points=M["plots"]["max_points"],
    threads: 1
    shell:
        "{PY} {SCRIPTS}/run_job.py --job {wildcards.dataset}/{wildcards.estimator}/{wildcards.variant}/seed_{wildcards.seed}"
        " --base-config {params.p[base]:q} --overrides {params.p[overrides]:q}"
        " --estimator {params.p[estimator]:q} --input {params.p[input]} --app {input.app}"
        " --scores {params.p[scores]:q} --trajectory {params.p[trajectory]:q}"
        " --score-app {input.score_app} --dir $(dirname {output})"
        " --truth={params.p[truth]:q} --sensor-truth={params.p[sensor_truth]:q}"
        " --max-points {params.max_points}"
