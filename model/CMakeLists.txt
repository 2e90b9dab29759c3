# cdi::model — the planar serial arm: parameters from YAML, rigid-body
# dynamics (M, C, g, Jacobians, friction, energy), flexible-joint extension,
# reference trajectories. Eigen only; no Simbody, no LCM.
cdi_add_library(model
  SOURCES src/arm_model.cc src/arm_dynamics.cc src/arm_parameters.cc src/trajectory.cc
          src/serial_chain.cc src/chain_dynamics.cc
  PUBLIC_DEPS cdi::common Eigen3::Eigen
  PRIVATE_DEPS pinocchio::pinocchio_default)

cdi_add_test(model_test
  SOURCES test/arm_dynamics_test.cc test/arm_parameters_test.cc test/config_test.cc test/trajectory_test.cc
  DEPS cdi::model)

cdi_add_test(chain_dynamics_test
  SOURCES test/chain_dynamics_test.cc
  DEPS cdi::model)
