# Google Benchmark programs. Figures and how to run them: bench/RESULTS.md.
add_executable(bench_core bench_core.cc)
target_link_libraries(bench_core PRIVATE pkbarrier::core benchmark::benchmark pkb_warnings)
if(PKB_BUILD_TESTS)
  # Registered under the Benchmark label so CI's `ctest -LE Benchmark` skips it; a short
  # smoke run still proves the programs work.
  add_test(NAME bench_core_smoke COMMAND bench_core --benchmark_min_time=0.01)
  set_tests_properties(bench_core_smoke PROPERTIES LABELS Benchmark)
endif()
add_executable(bench_vv bench_vv.cc)
target_link_libraries(bench_vv PRIVATE pkbarrier::core benchmark::benchmark pkb_warnings)
if(PKB_BUILD_TESTS)
  add_test(NAME bench_vv_smoke COMMAND bench_vv --benchmark_min_time=0.01)
  set_tests_properties(bench_vv_smoke PROPERTIES LABELS Benchmark)
endif()

# Level-set solver (issue 4): whole air3D solves, seconds each; not a ctest test (even a
# smoke run takes seconds and the fine grid a minute).
add_executable(bench_levelset bench_levelset.cc)
target_link_libraries(bench_levelset PRIVATE pkbarrier::core benchmark::benchmark pkb_warnings)

# HTTP load test of `pkbarrier serve` (bench/load_test.sh runs it against a server). Needs
# cpp-httplib, as the server does; built only with the server, and skipped (with a
# message) if the package cannot be found, so that the build stays green without it.
if(PKB_BUILD_API AND PKB_BUILD_SERVER)
  find_package(PkgConfig QUIET)
  find_package(Threads REQUIRED)
  if(PkgConfig_FOUND)
    pkg_check_modules(PKB_BENCH_HTTPLIB QUIET IMPORTED_TARGET cpp-httplib)
  endif()
  if(PKB_BENCH_HTTPLIB_FOUND)
    add_executable(load_test load_test.cc)
    target_link_libraries(load_test PRIVATE PkgConfig::PKB_BENCH_HTTPLIB nlohmann_json::nlohmann_json
      Threads::Threads pkb_warnings)
  else()
    message(STATUS "bench: cpp-httplib not found, load_test not built")
  endif()
endif()

# CSV of the chapter VI and V x_DS trajectories for docs/VARIABLE_VELOCITY.md (tools/vv_figure.py).
add_executable(vv_xds_dump vv_xds_dump.cc)
target_link_libraries(vv_xds_dump PRIVATE pkbarrier::core pkb_warnings)

# The chapter V level-set study for docs/LEVELSET.md (convergence, band cross-check,
# validation by engagements; tools/levelset_figure.py draws the figure).
add_executable(capture_study capture_study.cc)
target_link_libraries(capture_study PRIVATE pkbarrier::core pkb_warnings)

# The cost model against measurement per kind (api/cost.h; bench/RESULTS.md): forks one child
# per run; not a ctest test (the level-set cases take seconds).
if(PKB_BUILD_API)
  add_executable(cost_calibration cost_calibration.cc)
  target_link_libraries(cost_calibration PRIVATE pkbarrier::api pkb_warnings)
endif()

# The x_DS followed in the strength of thrust and drag (docs/VARIABLE_VELOCITY.md §5c).
add_executable(vv_continuation vv_continuation.cc)
target_link_libraries(vv_continuation PRIVATE pkbarrier::core pkb_warnings)

# The convergence study of the 5-D capture region at (850, 780) ft/s (docs/VV_CONVERGENCE.md).
add_executable(vv_convergence vv_convergence.cc)
target_link_libraries(vv_convergence PRIVATE pkbarrier::core pkb_warnings)
