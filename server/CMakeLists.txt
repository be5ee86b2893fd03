# server/ — the pkbarrier executable: a subcommand dispatcher (main.cc). `analyze` runs one
# request from a file or stdin; `serve` is the HTTP service (library pkbarrier_server, so
# that tests run it in-process).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
# prometheus-cpp: only its core (Registry, families, TextSerializer); /metrics is our own
# httplib route, so neither the pull (civetweb) nor the push part is linked.
find_package(prometheus-cpp CONFIG REQUIRED)
# CLI11 (header-only): the flags, environment variables and --help of the subcommands.
find_package(CLI11 CONFIG REQUIRED)
# SQLite (Debian libsqlite3-dev): the embedded durable store (issue 13, src/store/). Its
# types stay in the .cc files, so it is linked PRIVATE.
find_package(SQLite3 REQUIRED)
# hiredis (Debian libhiredis-dev): the client of the distributed store (issue 13,
# src/store/redis_*: `--store redis://…`, `pkbarrier worker`). Linked PRIVATE likewise.
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)
set_package_properties(spdlog PROPERTIES TYPE REQUIRED PURPOSE "JSON logs of the service")
set_package_properties(prometheus-cpp PROPERTIES TYPE REQUIRED PURPOSE "the metrics and their text exposition")
set_package_properties(CLI11 PROPERTIES TYPE REQUIRED PURPOSE "command-line flags of pkbarrier")
set_package_properties(SQLite3 PROPERTIES TYPE REQUIRED PURPOSE "the embedded durable store of operations and results")

# The dashboard: web/*.{html,js,css} and Plotly.js (npm plotly.js-dist-min, pinned in
# package-lock.json) embedded into the binary by web/embed_assets.cmake and served at / and
# /web/{file}: the service needs no files at run time and no network (no CDN).
set(PKB_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../web)
get_filename_component(PKB_WEB_DIR ${PKB_WEB_DIR} ABSOLUTE)
get_filename_component(PKB_PLOTLY_JS ${CMAKE_CURRENT_SOURCE_DIR}/../node_modules/plotly.js-dist-min/plotly.min.js ABSOLUTE)
if(NOT EXISTS ${PKB_PLOTLY_JS})
  message(FATAL_ERROR "The dashboard embeds Plotly.js from ${PKB_PLOTLY_JS}, which is missing: "
                      "run `npm ci` in the repository root (tools/build.sh does it when node_modules/ lacks it; "
                      "tools/install_deps.sh installs node and npm).")
endif()
file(GLOB pkb_web_files CONFIGURE_DEPENDS ${PKB_WEB_DIR}/*.html ${PKB_WEB_DIR}/*.js ${PKB_WEB_DIR}/*.css)
set(pkb_web_assets "")
foreach(file IN LISTS pkb_web_files)
  get_filename_component(name ${file} NAME)
  list(APPEND pkb_web_assets "${name}=${file}")
endforeach()
list(APPEND pkb_web_assets "plotly.min.js=${PKB_PLOTLY_JS}")
set(pkb_web_generated "")
# Plotly also gzip-compressed once, here (1.5 MB instead of 4.8 MB for a remote browser;
# static_assets.cc serves it to clients that accept gzip). Without gzip: served as is.
find_program(PKB_GZIP gzip)
if(PKB_GZIP)
  set(pkb_plotly_copy ${CMAKE_CURRENT_BINARY_DIR}/web/plotly.min.js)
  add_custom_command(
    OUTPUT ${pkb_plotly_copy}.gz
    COMMAND ${CMAKE_COMMAND} -E copy ${PKB_PLOTLY_JS} ${pkb_plotly_copy}
    COMMAND ${PKB_GZIP} -9 -n -f ${pkb_plotly_copy}
    DEPENDS ${PKB_PLOTLY_JS}
    COMMENT "Compressing Plotly.js for the dashboard"
    VERBATIM)
  list(APPEND pkb_web_assets "plotly.min.js.gz=${pkb_plotly_copy}.gz")
  list(APPEND pkb_web_generated ${pkb_plotly_copy}.gz)
endif()
string(REPLACE ";" "|" pkb_web_assets_arg "${pkb_web_assets}")
set(PKB_STATIC_ASSETS_CC ${CMAKE_CURRENT_BINARY_DIR}/static_assets_data.cc)
add_custom_command(
  OUTPUT ${PKB_STATIC_ASSETS_CC}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${PKB_STATIC_ASSETS_CC} "-DASSETS=${pkb_web_assets_arg}"
          -P ${PKB_WEB_DIR}/embed_assets.cmake
  DEPENDS ${PKB_WEB_DIR}/embed_assets.cmake ${pkb_web_files} ${PKB_PLOTLY_JS} ${pkb_web_generated}
  COMMENT "Embedding the dashboard (web/) and Plotly.js"
  VERBATIM)
# .incbin reads the files when the object is assembled: rebuild it when one changes.
set_source_files_properties(${PKB_STATIC_ASSETS_CC} PROPERTIES OBJECT_DEPENDS "${pkb_web_files};${PKB_PLOTLY_JS};${pkb_web_generated}")

add_library(pkbarrier_server
  src/access_tokens.cc
  src/analysis_service.cc
  src/analysis_service_cluster.cc
  src/config.cc
  src/connection_reactor.cc
  src/http_server.cc
  src/job_queue.cc
  src/metrics.cc
  src/operation.cc
  src/operation_store.cc
  src/problems.cc
  src/request_head.cc
  src/request_stream.cc
  src/resource_ids.cc
  src/result_cache.cc
  src/routes/analyses.cc
  src/routes/batches.cc
  src/routes/common.cc
  src/routes/health.cc
  src/progress_line.cc
  src/routes/operation_json.cc
  src/routes/operations.cc
  src/routes/prefer.cc
  src/routes/results.cc
  src/routes/result_exports.cc
  src/routes/route_table.cc
  src/routes/static.cc
  src/serve_command.cc
  src/static_assets.cc
  src/store/sqlite_database.cc
  src/store/sqlite_store.cc
  src/store/operation_journal.cc
  src/store/durable_result_cache.cc
  src/store/stored_intermediates.cc
  src/store/redis_connection.cc
  src/store/redis_cluster.cc
  src/store/cluster_result_cache.cc
  src/response_body.cc
  ${PKB_STATIC_ASSETS_CC}
)
add_library(pkbarrier::server ALIAS pkbarrier_server)
target_include_directories(pkbarrier_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(pkbarrier_server PUBLIC cxx_std_17)
# spdlog appears in the public headers of the service (loggers are passed in).
target_link_libraries(pkbarrier_server
  PUBLIC pkbarrier::api spdlog::spdlog Threads::Threads
  PRIVATE PkgConfig::HTTPLIB prometheus-cpp::core CLI11::CLI11 SQLite::SQLite3 PkgConfig::HIREDIS
          pkb_warnings)

add_executable(pkbarrier
  src/main.cc
  src/analyze_command.cc
)
target_include_directories(pkbarrier PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(pkbarrier PRIVATE pkbarrier::server pkbarrier::api CLI11::CLI11 pkb_warnings)
