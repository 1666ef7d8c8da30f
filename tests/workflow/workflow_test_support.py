"""Shared by the workflow tests (tests/workflow.cmake): paths and a Snakemake runner."""
import os
import re
import subprocess
import sys

ROOT = os.environ.get("WHEELINS_SOURCE_DIR") or os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__))))
BUILD = os.environ.get("WHEELINS_BUILD_DIR") or os.path.join(ROOT, "build", "release")
SCRIPTS = os.path.join(ROOT, "workflow", "scripts")
SNAKEFILE = os.path.join(ROOT, "workflow", "Snakefile")
SNAKEMAKE = "/usr/bin/snakemake"
sys.path.insert(0, SCRIPTS)


def snakemake(workdir, manifest_path, out, *extra):
    """Runs Snakemake in its own working directory (its lock and .snakemake/ stay there)."""
    cmd = [SNAKEMAKE, "-s", SNAKEFILE, "--cores", "2", "--directory", workdir,
           "--config", "manifest=" + manifest_path, "out=" + out, "build=" + BUILD] + list(extra)
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def job_counts(text):
    """{rule: count} of Snakemake's 'Job stats' table."""
    counts = {}
    block = text.split("Job stats:", 1)
    if len(block) < 2:
        return counts
    for line in block[1].splitlines()[3:]:
        m = re.match(r"^(\w+)\s+(\d+)(\s+\d+\s+\d+)?\s*$", line)
        if not m:
            break
        counts[m.group(1)] = int(m.group(2))
    return counts
