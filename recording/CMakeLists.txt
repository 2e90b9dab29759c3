# cdi::recording — a lab's CSV recording of an arm into an LCM log in cdi's
# message set (cdi-import): header and row validation, units, torque from
# motor currents, the sample times (nominal rate, gaps, bursts, steps), each
# state checked as a live one and signed as it is written. An LCM edge
# library beside cdi::messages: the core never sees it.
cdi_add_library(recording
  SOURCES src/sample_times.cc src/csv_import.cc
  PUBLIC_DEPS cdi::messages cdi::model
  PRIVATE_DEPS cdi::common
  LCM)

cdi_add_test(recording_test
  SOURCES test/sample_times_test.cc test/csv_import_test.cc
  DEPS cdi::recording)
