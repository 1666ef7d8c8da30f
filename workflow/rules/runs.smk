# One job per (dataset, estimator, variant, seed): run + scoring (run_job.py),
# then the decimated series of the plots (series.py), a step of its own so
# that changing the plots never re-runs an estimator.


def run_inputs(wildcards):
    ds = M["datasets"][wildcards.dataset]
    inputs = {"app": APP["run"], "score_app": APP["score"],
              "scripts": [os.path.join(SCRIPTS, f) for f in ("run_job.py", "derive_config.py")]}
    if "configs" in ds:
        inputs["config"] = ds["configs"][mf.config_kind(M["estimators"][wildcards.estimator])]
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
    }


JOB_DIR = OUT + "/runs/{dataset}/{estimator}/{variant}/seed_{seed}"


rule run:
    input:
        unpack(run_inputs),
    output:
        JOB_DIR + "/status.json",
    log:
        JOB_DIR + "/run.log",
    params:
        p=run_params,
    # The estimator's threads (manifest.threads: smoother.threads of the smoothers, 1 for the
    # EKF): Snakemake runs as many jobs at once as --cores allow, Slurm gets --cpus-per-task.
    threads: lambda wc: mf.threads(M, wc.estimator, wc.variant)
    shell:
        "{PY} {SCRIPTS}/run_job.py --job {wildcards.dataset}/{wildcards.estimator}/{wildcards.variant}/seed_{wildcards.seed}"
        " --base-config {params.p[base]:q} --overrides {params.p[overrides]:q}"
        " --estimator {params.p[estimator]:q} --input {params.p[input]} --app {input.app}"
        " --scores {params.p[scores]:q} --trajectory {params.p[trajectory]:q}"
        " --score-app {input.score_app} --dir $(dirname {output})"
        " --truth={params.p[truth]:q} --threads {threads}"


rule series:
    input:
        JOB_DIR + "/status.json",
        os.path.join(SCRIPTS, "series.py"),
    output:
        JOB_DIR + "/series.npz",
    params:
        input=lambda wc: M["estimators"][wc.estimator]["input"],
        sensor_truth=lambda wc: mf.sensor_truth(M, OUT, wc.dataset, wc.seed),
        max_points=M["plots"]["max_points"],
    shell:
        "{PY} {SCRIPTS}/series.py --dir $(dirname {output}) --input {params.input}"
        " --sensor-truth={params.sensor_truth:q} --max-points {params.max_points}"
