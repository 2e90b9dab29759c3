# Multi-process integration tests: real cdi processes, real lcm-logger, over
# LCM multicast. They must run inside the private network namespace that
# scripts/test.sh creates (scripts/in-netns.sh); each test uses its own port.
set(CDI_PYTHON ${CDI_VENV}/bin/python)
foreach(name closed_loop observer reaction launcher sweep import_plot faults_network faults_process safety)
  add_test(NAME integration.${name}
           COMMAND ${CDI_PYTHON} -m unittest -v test_${name}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/integration)
  set_tests_properties(integration.${name} PROPERTIES
    LABELS "integration" TIMEOUT 600 RUN_SERIAL TRUE
    ENVIRONMENT "CDI_BUILD_DIR=${CMAKE_BINARY_DIR};PYTHONPATH=${CMAKE_SOURCE_DIR}/python")
endforeach()

# Install into a temporary prefix and build the out-of-tree example against it.
add_test(NAME install.example
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_example.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                 ${PROJECT_VERSION})
set_tests_properties(install.example PROPERTIES LABELS "integration" TIMEOUT 600)
