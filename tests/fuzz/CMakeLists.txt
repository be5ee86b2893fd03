# The libFuzzer targets, as a standalone CMake project used only by tools/fuzz.sh:
#   cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++-14
# It builds core/ and api/ from the same sources as the main build, with clang's coverage
# instrumentation (-fsanitize=fuzzer-no-link) and ASan + UBSan (every UB report aborts), and
# links each target with -fsanitize=fuzzer. The top-level CMakeLists.txt is not involved.
cmake_minimum_required(VERSION 3.18)

# The project version (it becomes the api's kCodeVersion) is the top-level one.
get_filename_component(PKB_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
file(STRINGS "${PKB_ROOT}/CMakeLists.txt" pkb_project_line REGEX "^project\\(pkbarrier VERSION")
string(REGEX MATCH "VERSION ([0-9.]+)" _ "${pkb_project_line}")
project(pkbarrier_fuzz VERSION ${CMAKE_MATCH_1} LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzzers need clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# core/ and api/ link this target for their warning flags; the -Werror build is the main
# (g++) one, so clang only reports here.
add_library(pkb_warnings INTERFACE)
target_compile_options(pkb_warnings INTERFACE -Wall -Wextra)

set(PKB_SANITIZERS address,undefined)
add_compile_options(-fsanitize=fuzzer-no-link,${PKB_SANITIZERS} -fno-sanitize-recover=all
                    -fno-omit-frame-pointer)
add_link_options(-fsanitize=${PKB_SANITIZERS})

add_subdirectory(${PKB_ROOT}/core ${CMAKE_CURRENT_BINARY_DIR}/core)
add_subdirectory(${PKB_ROOT}/api ${CMAKE_CURRENT_BINARY_DIR}/api)

# request_fuzzer: ParseAnalysisRequest (default Limits) → Canonicalize, and the problem
# document of a rejected body. Never RunAnalysis (slow numerics).
add_executable(request_fuzzer request_fuzzer.cc)
target_link_libraries(request_fuzzer PRIVATE pkbarrier::api pkb_warnings)
target_link_options(request_fuzzer PRIVATE -fsanitize=fuzzer)
