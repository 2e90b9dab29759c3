# cdi::reaction — the tracking controller and (reaction issue) the mode state
# machine. Eigen + cdi::model; no Simbody, no LCM.
cdi_add_library(reaction
  SOURCES src/tracking_controller.cc src/reaction_controller.cc
  PUBLIC_DEPS cdi::model cdi::common)

cdi_add_test(reaction_test
  SOURCES test/tracking_controller_test.cc test/reaction_controller_test.cc
  DEPS cdi::reaction cdi::plant)
