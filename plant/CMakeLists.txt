# cdi::plant — the Simbody plant (rigid and flexible-joint arms), scenario
# external forces, the sensor model. No LCM.
cdi_add_library(plant
  SOURCES src/arm_plant.cc src/scenario.cc src/sensor_model.cc src/simbody_chain.cc
          src/arm_sensors.cc
  PUBLIC_DEPS cdi::model cdi::common
  PRIVATE_DEPS ${Simbody_LIBRARIES})
target_include_directories(cdi_plant SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})

cdi_add_test(plant_test
  SOURCES test/simbody_planar_test.cc test/sensor_scenario_test.cc
  DEPS cdi::plant cdi::model)

cdi_add_test(simbody_chain_test
  SOURCES test/simbody_chain_test.cc
  DEPS cdi::plant cdi::model)
