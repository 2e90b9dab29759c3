# Benchmarks print figures and the command that made them; nothing here is a test.
add_executable(cdi-bench-plant plant_bench.cc)
target_link_libraries(cdi-bench-plant PRIVATE cdi::sim cdi_warnings)
target_compile_definitions(cdi-bench-plant PRIVATE CDI_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(cdi-bench-observer observer_bench.cc)
target_link_libraries(cdi-bench-observer PRIVATE cdi::sim cdi_warnings)
target_compile_definitions(cdi-bench-observer PRIVATE CDI_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(cdi-bench-lcm lcm_roundtrip_bench.cc)
target_link_libraries(cdi-bench-lcm PRIVATE lcm cdi_warnings)

add_executable(cdi-bench-sweep sweep_bench.cc)
target_link_libraries(cdi-bench-sweep PRIVATE cdi::sweep cdi_warnings)
target_compile_definitions(cdi-bench-sweep PRIVATE CDI_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(cdi-bench-glr glr_bench.cc)
target_link_libraries(cdi-bench-glr PRIVATE cdi::sweep cdi_warnings)
target_compile_definitions(cdi-bench-glr PRIVATE CDI_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
