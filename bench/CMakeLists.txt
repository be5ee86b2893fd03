# Google Benchmark programs. Figures and how to run them: bench/RESULTS.md.
add_executable(bench_core bench_core.cc)
target_link_libraries(bench_core PRIVATE pkbarrier::core benchmark::benchmark pkb_warnings)
if(PKB_BUILD_TESTS)
  # Registered under the Benchmark label so CI's `ctest -LE Benchmark` skips it; a short
  # smoke run still proves the programs work.
  add_test(NAME bench_core_smoke COMMAND bench_core --benchmark_min_time=0.01)
  set_tests_properties(bench_core_smoke PROPERTIES LABELS Benchmark)
endif()
