# cdi::plant — the Simbody plant (rigid and flexible-joint arms), scenario
# external forces, the sensor model. No LCM.
cdi_add_library(plant
  SOURCES src/scenario.cc src/sensor_model.cc src/simbody_arm.cc
  PUBLIC_DEPS cdi::model cdi::common
  PRIVATE_DEPS ${Simbody_LIBRARIES})
target_include_directories(cdi_plant SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
