# cdi::faults — seeded, deterministic fault plans and the network-fault
# injector that cdi's LCM edge applies where a datagram is received
# (docs/theory/faults.md). No LCM: the decisions are plain functions of the plan.
cdi_add_library(faults
  SOURCES src/fault_plan.cc src/fault_injector.cc
  PRIVATE_DEPS cdi::common)

cdi_add_test(faults_test
  SOURCES test/fault_test.cc
  DEPS cdi::faults cdi::common)
