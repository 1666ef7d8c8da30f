# The apps and the simulated datasets (docs/datasets.md).


rule build_apps:
    output:
        APP["run"],
        APP["simulate"],
        APP["score"],
    threads: 2
    log:
        OUT + "/logs/build_apps.log",
    shell:
        "(cmake -S {ROOT} -B {BUILD} -DCMAKE_BUILD_TYPE=Release && "
        " cmake --build {BUILD} -j{threads} --target wheelins_run wheelins_simulate wheelins_score)"
        " > {log} 2>&1"


def simulation_definition(wildcards):
    ds = M["datasets"][wildcards.dataset]
    if "simulate" not in ds:
        raise ValueError("dataset %s is not simulated" % wildcards.dataset)
    return ds["simulate"]


# One simulated dataset for one seed, into OUT/data/<dataset>/seed_<seed>/.
rule simulate:
    input:
        definition=simulation_definition,
        app=APP["simulate"],
    output:
        touch(OUT + "/data/{dataset}/seed_{seed}/generated.ok"),
    log:
        OUT + "/logs/simulate/{dataset}_seed_{seed}.log",
    shell:
        "{input.app} --config {input.definition} --output $(dirname {output}) --seed {wildcards.seed}"
        " --minloglevel=1 > {log} 2>&1"
