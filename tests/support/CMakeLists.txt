# What the tests that talk to a real server share: HTTP over plain sockets (raw_http.h)
# and `pkbarrier serve` as a child process (serve_process.h), `redis-server` likewise
# (redis_process.h); temp_dir.h is header-only.
add_library(pkb_test_support STATIC raw_http.cc serve_process.cc redis_process.cc)
target_include_directories(pkb_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(pkb_test_support PUBLIC nlohmann_json::nlohmann_json PRIVATE pkb_warnings)
