cmake_minimum_required(VERSION 3.22)
project(cdi VERSION 0.2.0 LANGUAGES C CXX)

# cdi: sensorless collision detection, isolation and reaction for robot arms.
# One library per top-level folder, each exported as cdi::<folder>.

option(CDI_STRICT_WARNINGS "Treat compiler warnings as errors in cdi targets" ON)
option(CDI_BUILD_TESTS "Build the ctest suite" ON)
option(CDI_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(CDI_FUZZ "Build the libFuzzer targets (clang; scripts/fuzz.sh)" OFF)
set(CDI_VENV "${CMAKE_SOURCE_DIR}/.venv" CACHE PATH "Project Python venv (LCM wheel, numpy, matplotlib)")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Simbody REQUIRED)
find_package(SUNDIALS REQUIRED COMPONENTS cvode)
find_package(yaml-cpp REQUIRED)
# Pinocchio's C++ library from its official wheel (scripts/requirements.txt),
# found under the venv's cmeel.prefix (scripts/build.sh puts it on the prefix path).
set(Boost_NO_WARN_NEW_VERSIONS ON)  # the wheel's Boost is newer than this CMake's FindBoost
find_package(pinocchio 4 REQUIRED)
# Eigen chooses its heap allocator when it is compiled: std::malloc where
# that is aligned enough (glibc, 64 bit, 16-byte alignment), else a
# hand-made one that stores the malloc'd pointer before the block. Under
# AddressSanitizer (__SANITIZE_ADDRESS__, which gcc defines) Eigen 3.4 takes
# the hand-made one, while Pinocchio's library (the wheel, not instrumented)
# keeps std::malloc: a pinocchio::Data that the library builds and our code
# destroys would be freed by the wrong allocator (ASan: heap-buffer-overflow
# in handmade_aligned_free). A sanitized build tells Eigen that malloc is
# aligned, as it is (ASan's malloc aligns to 16 bytes on x86-64 like glibc's;
# model/test/chain_dynamics_test.cc checks it), so both sides use malloc and free.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
  set_property(TARGET Eigen3::Eigen APPEND PROPERTY INTERFACE_COMPILE_DEFINITIONS EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
find_package(tinyxml2 REQUIRED CONFIG)  # URDF reading in cdi::model (Debian libtinyxml2-dev)
find_package(CLI11 REQUIRED)
find_package(lcm 1.5 REQUIRED)
include(${LCM_USE_FILE})  # lcm_wrap_types, lcm_add_library
find_package(Threads REQUIRED)
# libsodium (Debian libsodium-dev): the keyed BLAKE2b of the authenticated bus (messages/).
find_package(PkgConfig REQUIRED)
pkg_check_modules(sodium REQUIRED IMPORTED_TARGET libsodium)
find_package(Java COMPONENTS Development)

# Warning flags for cdi's own targets only (no global flags).
add_library(cdi_warnings INTERFACE)
target_compile_options(cdi_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual
  $<$<BOOL:${CDI_STRICT_WARNINGS}>:-Werror>)

include(GNUInstallDirs)
# Installed apps find the wheels' shared libraries (Pinocchio's, in the venv's
# cmeel.prefix) where they were linked from; CMake leaves paths inside the
# source tree (the venv) out of the install RPATH by itself.
get_target_property(cdi_pinocchio_lib pinocchio::pinocchio_default IMPORTED_LOCATION_RELEASE)
if(NOT cdi_pinocchio_lib)
  get_target_property(cdi_pinocchio_lib pinocchio::pinocchio_default IMPORTED_LOCATION_NOCONFIG)
endif()
if(cdi_pinocchio_lib)
  get_filename_component(cdi_pinocchio_libdir "${cdi_pinocchio_lib}" DIRECTORY)
  list(APPEND CMAKE_INSTALL_RPATH "${cdi_pinocchio_libdir}")
endif()
include(CMakePackageConfigHelpers)
set(CDI_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/cdi)

# Adds a library cdi_<name> with alias cdi::<name>, public include dir
# <folder>/include, sources given; installed with its headers in the export
# set cdiTargets (the core, no LCM) or, with LCM, cdiLcmTargets.
function(cdi_add_library name)
  cmake_parse_arguments(A "LCM" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(cdi_${name} ${A_SOURCES})
  add_library(cdi::${name} ALIAS cdi_${name})
  set_target_properties(cdi_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(cdi_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(cdi_${name} PUBLIC ${A_PUBLIC_DEPS}
                        PRIVATE $<BUILD_INTERFACE:cdi_warnings> ${A_PRIVATE_DEPS})
  set(export cdiTargets)
  if(A_LCM)
    set(export cdiLcmTargets)
  endif()
  install(TARGETS cdi_${name} EXPORT ${export}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

if(CDI_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Adds a GoogleTest executable and registers its tests with ctest (nothing
# with CDI_BUILD_TESTS=OFF); the shared test helpers (test/support/) are on its
# include path; INCLUDES: further private include folders.
function(cdi_add_test name)
  if(NOT CDI_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(A "" "" "SOURCES;DEPS;LABELS;INCLUDES" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_DEPS} GTest::gtest GTest::gtest_main cdi_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/test/support ${A_INCLUDES})
  target_compile_definitions(${name} PRIVATE CDI_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;${A_LABELS}")
endfunction()

add_subdirectory(lcmtypes)
add_subdirectory(common)
add_subdirectory(model)
add_subdirectory(plant)
add_subdirectory(observer)
add_subdirectory(reaction)
add_subdirectory(reference)
add_subdirectory(sim)
add_subdirectory(sweep)
add_subdirectory(faults)
add_subdirectory(messages)
add_subdirectory(recording)
add_subdirectory(apps)
if(CDI_BUILD_TESTS)
  add_subdirectory(test)
endif()
if(CDI_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(CDI_FUZZ)
  add_subdirectory(test/fuzz)
endif()

# The CMake package: find_package(cdi CONFIG) gives cdi::common, cdi::model,
# cdi::plant, cdi::observer, cdi::reaction, cdi::reference, cdi::sim,
# cdi::sweep (no LCM), and cdi::lcmtypes, cdi::messages, cdi::recording where LCM
# is found.
install(EXPORT cdiTargets NAMESPACE cdi:: DESTINATION ${CDI_INSTALL_CMAKEDIR} FILE cdiTargets.cmake)
install(EXPORT cdiLcmTargets NAMESPACE cdi:: DESTINATION ${CDI_INSTALL_CMAKEDIR} FILE cdiLcmTargets.cmake)
# The prefix the build found Pinocchio in (the libpinocchio wheel's cmeel.prefix):
# the package looks there first, so that a user's project needs only cdi's prefix.
get_filename_component(CDI_PINOCCHIO_PREFIX "${pinocchio_DIR}/../../.." ABSOLUTE)
configure_package_config_file(cmake/cdiConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/cdiConfig.cmake
                              INSTALL_DESTINATION ${CDI_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cdiConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cdiConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/cdiConfigVersion.cmake
        DESTINATION ${CDI_INSTALL_CMAKEDIR})
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cdi/config)
