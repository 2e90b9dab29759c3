# cdi::common — validated YAML configuration reading (errors name file, key,
# value and what was expected), the regular-file check of every input, the
# atomic output-file writer, the exit codes every program shares and what
# SIGINT/SIGTERM do in every program (interrupt.h).
cdi_add_library(common
  SOURCES src/config.cc src/atomic_file.cc src/input_file.cc src/interrupt.cc
  PUBLIC_DEPS yaml-cpp Eigen3::Eigen)

cdi_add_test(common_test
  SOURCES test/atomic_file_test.cc test/config_test.cc test/input_file_test.cc test/interrupt_test.cc
  DEPS cdi::common)
