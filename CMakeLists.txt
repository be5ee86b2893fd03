cmake_minimum_required(VERSION 3.18)
project(pkbarrier VERSION 0.1.0 LANGUAGES CXX)

include(FeatureSummary)

option(PKB_BUILD_TESTS "Build the unit and integration tests" ON)
option(PKB_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
option(PKB_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(PKB_BUILD_API "Build api/ (JSON contract)" ON)
option(PKB_BUILD_SERVER "Build the pkbarrier executable (needs api/)" ON)
option(PKB_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
set_package_properties(Eigen3 PROPERTIES TYPE REQUIRED PURPOSE "linear algebra in core/")
set_package_properties(SUNDIALS PROPERTIES TYPE REQUIRED PURPOSE "CVODE backward integration")
set_package_properties(nlohmann_json PROPERTIES TYPE REQUIRED PURPOSE "JSON mapping in api/")

# Warnings for our own targets only (never for the packages' headers).
add_library(pkb_warnings INTERFACE)
target_compile_options(pkb_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${PKB_WARNINGS_AS_ERRORS}>:-Werror>)
if(PKB_SANITIZE)
  # GCC 12 reports -Wmaybe-uninitialized inside libstdc++'s <regex> (std::function in
  # _StateT) once ASan instrumentation changes inlining; cpp-httplib's routes instantiate it
  # in server/. A false positive in a system header: keep it a warning in this build only.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
                      $<$<CXX_COMPILER_ID:GNU>:-Wno-error=maybe-uninitialized>)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(core)
if(PKB_BUILD_API)
  add_subdirectory(api)
endif()
if(PKB_BUILD_API AND PKB_BUILD_SERVER)
  add_subdirectory(server)
endif()

if(PKB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  set_package_properties(GTest PROPERTIES TYPE OPTIONAL PURPOSE "unit tests")
  add_subdirectory(tests)
endif()
if(PKB_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  set_package_properties(benchmark PROPERTIES TYPE OPTIONAL PURPOSE "bench/ programs")
  add_subdirectory(bench)
endif()

feature_summary(WHAT ALL)
