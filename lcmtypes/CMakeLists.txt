# The cdi LCM message set (package `cdi`), generated for C++ (header-only
# target cdi::lcmtypes), Python (build/lcmtypes/python, for analysis) and Java
# (build/lcmtypes/cdi_lcmtypes.jar, for lcm-spy).
file(GLOB CDI_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cdi/*.lcm)

lcm_wrap_types(
  CPP_HEADERS cdi_cpp_headers
  PYTHON_SOURCES cdi_python_sources
  DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/cpp
  ${CDI_LCM_FILES})
lcm_add_library(cdi_lcmtypes CPP ${cdi_cpp_headers})
# SYSTEM: generated code is not held to cdi's warning flags.
target_include_directories(cdi_lcmtypes SYSTEM INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/cpp>
                                                        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cdi_lcmtypes INTERFACE lcm)
set_target_properties(cdi_lcmtypes PROPERTIES EXPORT_NAME lcmtypes)
add_library(cdi::lcmtypes ALIAS cdi_lcmtypes)
install(TARGETS cdi_lcmtypes EXPORT cdiLcmTargets)
install(FILES ${cdi_cpp_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cdi)

# Python: lcm_wrap_types writes into DESTINATION; keep Python in its own tree.
lcm_wrap_types(
  PYTHON_SOURCES cdi_py
  DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/python
  ${CDI_LCM_FILES})
add_custom_target(cdi_lcmtypes_python ALL DEPENDS ${cdi_py})
install(DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/python/cdi DESTINATION ${CMAKE_INSTALL_DATADIR}/cdi/python
        FILES_MATCHING PATTERN "*.py")

if(Java_FOUND)
  include(UseJava)
  lcm_wrap_types(
    JAVA_SOURCES cdi_java
    DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/java
    ${CDI_LCM_FILES})
  get_target_property(_lcm_jar lcm-java JAR_FILE)
  add_jar(cdi_lcmtypes_jar SOURCES ${cdi_java} INCLUDE_JARS ${_lcm_jar}
          OUTPUT_NAME cdi_lcmtypes)
  install_jar(cdi_lcmtypes_jar DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
else()
  message(WARNING "No JDK: the Java message types (for lcm-spy) are not built")
endif()
