# cdi::model — the arm descriptions and their dynamics: planar
# arms from YAML (dynamics: M, C, g, Jacobians, friction, energy, the
# flexible-joint extension), spatial serial chains (SerialChain) from a URDF
# plus a cdi robot YAML, reference trajectories. Eigen, yaml-cpp (through
# cdi::common), tinyxml2 and Pinocchio (private: the chains' dynamics,
# chain_dynamics.h); no Simbody, no LCM.
cdi_add_library(model
  SOURCES src/arm.cc src/arm_model.cc src/arm_dynamics.cc src/arm_parameters.cc src/trajectory.cc
          src/serial_chain.cc src/chain_dynamics.cc src/chain_parameters.cc src/chain_motions.cc src/urdf.cc src/robot.cc
  PUBLIC_DEPS cdi::common Eigen3::Eigen
  PRIVATE_DEPS pinocchio::pinocchio_default tinyxml2::tinyxml2)
# package:// URDF paths: after $CDI_PACKAGE_PATH, the venv's
# lib/python3*/site-packages/cmeel.prefix/share (example-robot-data).
set_source_files_properties(src/robot.cc PROPERTIES COMPILE_DEFINITIONS "CDI_DEFAULT_VENV=\"${CDI_VENV}\"")

cdi_add_test(model_test
  SOURCES test/arm_dynamics_test.cc test/arm_parameters_test.cc test/config_test.cc test/trajectory_test.cc
          test/urdf_test.cc test/robot_test.cc
  DEPS cdi::model)

cdi_add_test(chain_dynamics_test
  SOURCES test/chain_dynamics_test.cc test/chain_motions_test.cc test/chain_parameters_test.cc
  DEPS cdi::model)
