# cdi::messages — the edge between LCM and the core: channel names, message
# ↔ core-type translation with validation (reject and count, never apply),
# an allocation-free publisher, and the health/ready handshake.
cdi_add_library(messages
  SOURCES src/translate.cc src/lcm_node.cc src/wire.cc src/log_check.cc src/log_writer.cc
  PUBLIC_DEPS cdi::lcmtypes cdi::model cdi::plant cdi::faults cdi::common lcm
  LCM)

cdi_add_test(messages_test
  SOURCES test/translate_test.cc test/log_check_test.cc
  DEPS cdi::messages)
