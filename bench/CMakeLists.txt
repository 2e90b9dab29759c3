# Benchmarks print figures and the command that made them; nothing here is a test.
# cdi_add_bench(name source deps...): an executable that knows the source tree
# (CDI_SOURCE_DIR, for the configs).
function(cdi_add_bench name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} cdi_warnings)
  target_compile_definitions(${name} PRIVATE CDI_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endfunction()

cdi_add_bench(cdi-bench-plant plant_bench.cc cdi::sim)
cdi_add_bench(cdi-bench-observer observer_bench.cc cdi::sim)
cdi_add_bench(cdi-bench-lcm lcm_roundtrip_bench.cc lcm)
cdi_add_bench(cdi-bench-sweep sweep_bench.cc cdi::sweep)
cdi_add_bench(cdi-bench-glr glr_bench.cc cdi::sweep)
cdi_add_bench(cdi-bench-glr-times glr_times_bench.cc cdi::observer)
cdi_add_bench(cdi-bench-log-check log_check_bench.cc cdi::messages)
cdi_add_bench(cdi-bench-chain-plant chain_plant_bench.cc cdi::sim cdi::plant cdi::model)
cdi_add_bench(cdi-bench-auth auth_bench.cc cdi::messages)
