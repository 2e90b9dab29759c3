# The processes. Each translates LCM messages at the edge and runs the core
# libraries; see each main.cc's header comment.
add_executable(cdi-plant cdi-plant/main.cc)
target_link_libraries(cdi-plant PRIVATE cdi::plant cdi::messages CLI11::CLI11 cdi_warnings)

add_executable(cdi-reaction cdi-reaction/main.cc)
target_link_libraries(cdi-reaction PRIVATE cdi::reaction cdi::messages CLI11::CLI11 cdi_warnings)

add_executable(cdi-observer cdi-observer/main.cc)
target_link_libraries(cdi-observer PRIVATE cdi::observer cdi::messages CLI11::CLI11 cdi_warnings)

add_executable(cdi-calibrate cdi-calibrate/main.cc)
target_link_libraries(cdi-calibrate PRIVATE cdi::sim cdi::messages CLI11::CLI11 cdi_warnings)

add_executable(cdi-reference cdi-reference/main.cc)
target_link_libraries(cdi-reference PRIVATE cdi::sim CLI11::CLI11 cdi_warnings)

foreach(app cdi-plant cdi-reaction cdi-observer cdi-calibrate cdi-reference)
  target_include_directories(${app} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
endforeach()

add_executable(cdi-import cdi-import/main.cc)
target_link_libraries(cdi-import PRIVATE cdi::recording cdi::messages CLI11::CLI11 cdi_warnings)
target_include_directories(cdi-import PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)

add_executable(cdi-faults cdi-faults/main.cc)
target_link_libraries(cdi-faults PRIVATE cdi::faults cdi::common CLI11::CLI11 cdi_warnings)
target_include_directories(cdi-faults PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)

add_executable(cdi-sweep cdi-sweep/main.cc)
target_link_libraries(cdi-sweep PRIVATE cdi::sweep CLI11::CLI11 cdi_warnings)
target_compile_definitions(cdi-sweep PRIVATE CDI_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_include_directories(cdi-sweep PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common ${CMAKE_CURRENT_BINARY_DIR}/generated)

# The source tree's git commit for the sweep's manifest (cdi_git_commit.h,
# CDI_GIT_COMMIT), refreshed at every build: a sweep folder records the code
# that wrote it, and a merge refuses shards of other code.
set(_cdi_git_commit_h ${CMAKE_CURRENT_BINARY_DIR}/generated/cdi_git_commit.h)
add_custom_target(cdi_git_commit ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${_cdi_git_commit_h}
          -P ${CMAKE_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${_cdi_git_commit_h}
  VERBATIM)
add_dependencies(cdi-sweep cdi_git_commit)

# --version on every app: the project() version. Installed apps keep finding
# liblcm and Pinocchio where they were linked from (the wheels in the venv):
# an install RPATH.
get_target_property(_cdi_lcm_lib lcm LOCATION)
get_filename_component(_cdi_lcm_libdir "${_cdi_lcm_lib}" DIRECTORY)
foreach(app cdi-plant cdi-reaction cdi-observer cdi-calibrate cdi-reference cdi-sweep cdi-import cdi-faults)
  target_compile_definitions(${app} PRIVATE CDI_VERSION="${PROJECT_VERSION}")
  set_target_properties(${app} PROPERTIES INSTALL_RPATH "${_cdi_lcm_libdir};${CMAKE_INSTALL_RPATH}")
  install(TARGETS ${app} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

# The shared command-line rule (apps/common/app_main.h).
cdi_add_test(apps_test
  SOURCES test/app_main_test.cc
  DEPS cdi::common CLI11::CLI11
  INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/common)
