# libFuzzer targets, one per parser (CDI_FUZZ=ON with clang; scripts/fuzz.sh
# builds them in build-san/ under ASan + UBSan and runs each for a fixed
# number of executions from the seed corpus in corpus/<target>/).
foreach(t lcm_decode yaml_configs fault_plan log_check urdf)
  add_executable(fuzz_${t} fuzz_${t}.cc)
  target_link_libraries(fuzz_${t} PRIVATE cdi::messages cdi::observer cdi::plant cdi::faults)
  target_compile_definitions(fuzz_${t} PRIVATE CDI_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
# The config readers of the tracking controller, the reaction and the sweep.
target_link_libraries(fuzz_yaml_configs PRIVATE cdi::reaction cdi::sweep)

# cdi-import's reader (cdi::recording) in process.
add_executable(fuzz_csv_import fuzz_csv_import.cc)
target_link_libraries(fuzz_csv_import PRIVATE cdi::recording)
target_compile_definitions(fuzz_csv_import PRIVATE CDI_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(fuzz_csv_import PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_csv_import PRIVATE -fsanitize=fuzzer)
