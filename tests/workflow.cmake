# Issue 11: the progress reporter (wheelins/core/progress.h) and the
# comparison workflow (workflow/, docs/workflow.md). The workflow tests are
# Python unittest (tests/workflow/) run with Debian's /usr/bin/python3; the
# end-to-end ones run Snakemake on the smoke dataset with this build's apps.
wheelins_test(test_progress SOURCES test_progress.cc DEPS wheelins_core)

set(WHEELINS_WORKFLOW_PYTHON /usr/bin/python3)
foreach(name compare_stats manifest results_schema dry_run end_to_end slurm outages doc_tables)
  add_test(NAME workflow_${name}
           COMMAND ${WHEELINS_WORKFLOW_PYTHON} -m unittest -v test_workflow_${name}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/workflow)
  set_tests_properties(workflow_${name} PROPERTIES
    ENVIRONMENT "WHEELINS_SOURCE_DIR=${PROJECT_SOURCE_DIR};WHEELINS_BUILD_DIR=${PROJECT_BINARY_DIR}"
    TIMEOUT 300)
endforeach()
# The Slurm profile against a real one-node Slurm that the test starts and stops
# (scripts/slurm_local.sh, as root; about a minute). Not in the sanitizer stage
# (label long); in CI's main stage (scripts/run_tests.sh runs every label).
# Where the machine cannot run Slurm (not root, no apt-get) it is skipped with the reason.
set_tests_properties(workflow_slurm PROPERTIES LABELS "long;slurm"
  SKIP_REGULAR_EXPRESSION "skipped 'no local Slurm on this machine")
