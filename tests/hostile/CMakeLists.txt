# The hostile-input suite (issue 12): a real HTTP server (tests/server/test_server.h's
# in-process TestServer: a real cpp-httplib server on 127.0.0.1:0 over a real service) fed
# the requests of the hostile review, asserting the corrected behaviour and the process's
# peak RSS (VmHWM, /proc/self/status). gtest_discover_tests runs every test in its own
# process, so each peak is that test's alone.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkb_add_test(hostile_memory_test SOURCES memory_test.cc
  LIBS pkbarrier::server PkgConfig::HTTPLIB LABELS hostile)
