# The hostile-input suite (issue 12), run by CI with the rest of ctest (label hostile):
# memory_test.cc drives the in-process TestServer (tests/server/test_server.h: a real
# cpp-httplib server on 127.0.0.1:0 over a real service) and bounds the process's peak RSS
# (VmHWM, /proc/self/status); connections_test.cc starts the real `pkbarrier serve`
# (tests/support/serve_process.h) and replays abuses over plain sockets, bounding the
# child's peak RSS from /proc/<pid>/status. gtest_discover_tests runs every test in its own
# process, so each peak is that test's alone.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkb_add_test(hostile_memory_test SOURCES memory_test.cc
  LIBS pkbarrier::server PkgConfig::HTTPLIB LABELS hostile)
pkb_add_test(hostile_test SOURCES connections_test.cc LIBS pkb_test_support nlohmann_json::nlohmann_json
  LABELS hostile)
add_dependencies(hostile_test pkbarrier)
target_compile_definitions(hostile_test PRIVATE PKB_CLI_PATH="$<TARGET_FILE:pkbarrier>")
