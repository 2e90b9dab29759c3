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

# cdi/messages/channels.h, generated at configure time from messages/channels.json (the
# channels, their traffic classes, the default URL; python/cdi_tools/paths.py reads the same
# file) into build/generated/messages/include, and installed beside the other headers.
include(${CMAKE_SOURCE_DIR}/cmake/SharedData.cmake)
set(cdi_messages_generated ${CMAKE_BINARY_DIR}/generated/messages/include)
cdi_generate_channels(${CMAKE_CURRENT_SOURCE_DIR}/channels.json ${CMAKE_CURRENT_SOURCE_DIR}/channels.h.in
                      ${cdi_messages_generated}/cdi/messages/channels.h)
target_include_directories(cdi_messages PUBLIC $<BUILD_INTERFACE:${cdi_messages_generated}>)
install(FILES ${cdi_messages_generated}/cdi/messages/channels.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cdi/messages)
