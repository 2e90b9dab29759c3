# Multi-process integration tests: real cdi processes, real lcm-logger, over
# LCM multicast. They must run inside the private network namespace that
# scripts/test.sh creates (scripts/in-netns.sh); each test uses its own port.
set(CDI_PYTHON ${CDI_VENV}/bin/python)
foreach(name closed_loop observer robot reaction launcher sweep slurm fa_report robots_report import_plot import_robot faults_network faults_process security safety atomic data_loss bounded_input input_defects options isolation sample_times)
  add_test(NAME integration.${name}
           COMMAND ${CDI_PYTHON} -m unittest -v test_${name}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/integration)
  set_tests_properties(integration.${name} PROPERTIES
    LABELS "integration" TIMEOUT 600 RUN_SERIAL TRUE
    ENVIRONMENT "CDI_BUILD_DIR=${CMAKE_BINARY_DIR};PYTHONPATH=${CMAKE_SOURCE_DIR}/python")
endforeach()

# Unit tests of the Python tools (test/python/): no process, no network; the
# generated message types come from this build.
foreach(name logs shared_data sweep_summary auth_paths)
  add_test(NAME python.${name}
           COMMAND ${CDI_PYTHON} -m unittest -v test_${name}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.${name} PROPERTIES
    LABELS "python" TIMEOUT 120
    ENVIRONMENT "CDI_BUILD_DIR=${CMAKE_BINARY_DIR};PYTHONPATH=${CMAKE_SOURCE_DIR}/python")
endforeach()

# Install into a temporary prefix and build the out-of-tree example against it.
add_test(NAME install.example
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_example.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                 ${PROJECT_VERSION})
set_tests_properties(install.example PROPERTIES LABELS "integration" TIMEOUT 600)

# The documentation: the generated reference pages equal the code, the MkDocs
# site and the Doxygen API reference build with zero warnings, every link and
# referenced file exists inside the repository, every public function states
# its parameters and result (scripts/docs.sh); and the link checker and the
# API-contract checker catch each kind of problem on a scratch tree.
add_test(NAME docs.build COMMAND ${CMAKE_SOURCE_DIR}/scripts/docs.sh ${CMAKE_BINARY_DIR})
set_tests_properties(docs.build PROPERTIES LABELS "docs" TIMEOUT 300)
add_test(NAME docs.checker COMMAND ${CDI_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check_docs.py --self-test)
set_tests_properties(docs.checker PROPERTIES LABELS "docs" TIMEOUT 60)
add_test(NAME docs.api_checker COMMAND ${CDI_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/check_api_docs.py --self-test)
set_tests_properties(docs.api_checker PROPERTIES LABELS "docs" TIMEOUT 60)
