# server/ — the pkbarrier executable: a subcommand dispatcher (main.cc). `analyze` runs one
# request from a file or stdin; `serve` is the HTTP service (library pkbarrier_server, so
# that tests run it in-process).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
set_package_properties(spdlog PROPERTIES TYPE REQUIRED PURPOSE "JSON logs of the service")

add_library(pkbarrier_server
  src/analysis_service.cc
  src/config.cc
  src/http_server.cc
  src/job_queue.cc
  src/metrics.cc
  src/operation.cc
  src/operation_store.cc
  src/result_cache.cc
  src/serve_command.cc
  src/sha256.cc
)
add_library(pkbarrier::server ALIAS pkbarrier_server)
target_include_directories(pkbarrier_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(pkbarrier_server PUBLIC cxx_std_17)
# spdlog appears in the public headers of the service (loggers are passed in).
target_link_libraries(pkbarrier_server
  PUBLIC pkbarrier::api spdlog::spdlog Threads::Threads
  PRIVATE PkgConfig::HTTPLIB pkb_warnings)

add_executable(pkbarrier
  src/main.cc
  src/analyze_command.cc
)
target_include_directories(pkbarrier PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(pkbarrier PRIVATE pkbarrier::server pkbarrier::api pkb_warnings)
