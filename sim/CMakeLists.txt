# cdi::sim — the processes' libraries wired together in one process (no LCM):
# plant + sensor + tracking controller + observers, for tests, calibration
# and batch sweeps; and its comparison with the CVODE reference.
cdi_add_library(sim
  SOURCES src/closed_loop.cc src/calibration.cc src/reference_comparison.cc
  PUBLIC_DEPS cdi::reference cdi::plant cdi::reaction cdi::observer)  # reference first: see reference/CMakeLists.txt

cdi_add_test(sim_test
  SOURCES test/observer_closed_loop_test.cc test/reaction_closed_loop_test.cc test/calibration_test.cc
  DEPS cdi::sim
  LABELS "slow")

# The Panda's identification, from the commanded motion and from its
# recordings alone (closed-loop bias measured).
cdi_add_test(spatial_identification_test
  SOURCES test/spatial_identification_test.cc
  DEPS cdi::sim
  LABELS "slow")
