# cdi::common — validated YAML configuration reading (errors name file, key,
# value and what was expected).
cdi_add_library(common
  SOURCES src/config.cc
  PUBLIC_DEPS yaml-cpp Eigen3::Eigen)
