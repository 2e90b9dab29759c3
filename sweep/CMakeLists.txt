# cdi::sweep — the detection benchmark at scale (docs/theory/statistical-limit.md), on top of
# cdi::sim: a sweep file's plan of collision and collision-free runs, their
# calibration, the in-process runs on all cores, ground-truth metrics, the
# statistical limit, and machine-readable rows. No LCM.
cdi_add_library(sweep
  SOURCES src/sweep_spec.cc src/sweep_plan.cc src/statistical_limit.cc src/sweep_runner.cc
  PUBLIC_DEPS cdi::sim Threads::Threads)

cdi_add_test(sweep_test
  SOURCES test/statistical_limit_test.cc test/sweep_test.cc
  DEPS cdi::sweep
  LABELS "slow")

cdi_add_test(robot_sweep_test
  SOURCES test/robot_sweep_test.cc
  DEPS cdi::sweep
  LABELS "slow")

cdi_add_test(robot_detection_test
  SOURCES test/robot_detection_test.cc
  DEPS cdi::sweep
  LABELS "slow")

# The header of rows.csv, generated at configure time from sweep/report_columns.json (which
# python/cdi_tools/sweep.py and scripts/check_docs.py read too) into build/generated/sweep.
include(${CMAKE_SOURCE_DIR}/cmake/SharedData.cmake)
cdi_generate_sweep_columns(${CMAKE_CURRENT_SOURCE_DIR}/report_columns.json
                           ${CMAKE_BINARY_DIR}/generated/sweep/sweep_columns.h)
target_include_directories(cdi_sweep PRIVATE ${CMAKE_BINARY_DIR}/generated/sweep)
