# Results table, paired comparison, plots, index.html, and the final check.
STATUS = [mf.job_dir(OUT, j) + "/status.json" for j in JOBS]
SERIES = [mf.job_dir(OUT, j) + "/series.npz" for j in JOBS]
TABLES = [OUT + "/" + f for f in ("results.csv", "results.json", "results.md", "comparison.csv", "pooled.csv",
                                  "comparison.md", "failed.json")]
PLOTS = [OUT + "/plots/" + f for f in
         ["%s_%s.png" % (ds, kind) for ds in M["datasets"]
          for kind in ("trajectory", "horizontal_error", "heading_error", "imu_errors", "outage_error")]
         + ["metrics.png", "runtime.png"]]
def script(name):  # the scripts are inputs: editing one redoes its step
    return os.path.join(SCRIPTS, name)


COMMON = "--manifest {MANIFEST:q} --root {ROOT:q} --out {OUT:q}"


rule collect:
    input:
        MANIFEST,
        STATUS,
        script("collect.py"),
        script("compare_stats.py"),
    output:
        TABLES,
    shell:
        "{PY} {SCRIPTS}/collect.py " + COMMON


rule plots:
    input:
        MANIFEST,
        SERIES,
        OUT + "/results.json",
        script("plots.py"),
    output:
        PLOTS,
    shell:
        "MPLBACKEND=Agg {PY} {SCRIPTS}/plots.py " + COMMON


rule report:
    input:
        TABLES,
        PLOTS,
        script("report_html.py"),
    output:
        OUT + "/index.html",
    shell:
        "{PY} {SCRIPTS}/report_html.py " + COMMON


# Says where the report is; fails, naming every failed job and its log, when
# any estimator run failed (the report is written all the same).
rule check:
    input:
        OUT + "/index.html",
        OUT + "/results.md",
        OUT + "/failed.json",
    output:
        OUT + "/check.ok",
    run:
        with open(input[2]) as f:
            failed = json.load(f)
        print("workflow: %d jobs, table %s, report %s" % (len(JOBS), os.path.abspath(input[1]),
                                                          os.path.abspath(input[0])))
        if failed:
            for f in failed:
                print("FAILED job %s: log %s\n%s" % (f["job"], f["log"], f["message"].rstrip()), file=sys.stderr)
            raise RuntimeError("%d of %d jobs failed (listed above); the others finished and are in %s"
                               % (len(failed), len(JOBS), input[0]))
        open(output[0], "w").write("%d jobs ok\n" % len(JOBS))
