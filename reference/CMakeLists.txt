# cdi::reference — the continuous-time closed loop (arm, tracking controller,
# scenario force, both observers' continuous states) as one ODE integrated by
# SUNDIALS CVODE. Independent of Simbody; Eigen + cdi::model + the observer
# and reaction libraries for their equations and parameters.
#
# Simbody's libSimTKmath exports its own, older copies of SUNDIALS' N_Vector
# functions (N_VNew_Serial, ...). In a binary that links both, the first in
# link order wins. SUNDIALS is therefore a PUBLIC dependency listed before
# any Simbody library reaches the link line (cdi::sim names cdi::reference
# first), and RunReference() checks at run time which library it got.
cdi_add_library(reference
  SOURCES src/cvode_closed_loop.cc
  PUBLIC_DEPS SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
              cdi::model cdi::reaction cdi::observer cdi::plant
  PRIVATE_DEPS ${CMAKE_DL_LIBS})

cdi_add_test(reference_test
  SOURCES test/cvode_closed_loop_test.cc
  DEPS cdi::reference cdi::sim
  LABELS "slow")

cdi_add_test(robot_reference_test
  SOURCES test/robot_reference_test.cc
  DEPS cdi::reference cdi::sim)
