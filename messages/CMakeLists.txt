# cdi::messages — the edge between LCM and the core: channel names, message
# ↔ core-type translation with validation (reject and count, never apply),
# an allocation-free publisher, the health/ready handshake, and the
# authenticated bus (auth.h: keys, MAC, replay window, permissions).
cdi_add_library(messages
  SOURCES src/translate.cc src/lcm_node.cc src/auth.cc src/log_check.cc src/log_writer.cc
  PUBLIC_DEPS cdi::lcmtypes cdi::model cdi::plant cdi::faults cdi::common lcm
  PRIVATE_DEPS PkgConfig::sodium
  LCM)

cdi_add_test(messages_test
  SOURCES test/translate_test.cc test/log_check_test.cc test/auth_test.cc test/largest_allocation.cc
  DEPS cdi::messages)
