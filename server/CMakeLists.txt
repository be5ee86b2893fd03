# server/ — the pkbarrier executable: a subcommand dispatcher (main.cc). `analyze` runs one
# request from a file or stdin; the HTTP `serve` subcommand will be added here later.
add_executable(pkbarrier
  src/main.cc
  src/analyze_command.cc
)
target_include_directories(pkbarrier PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(pkbarrier PRIVATE pkbarrier::api pkb_warnings)
