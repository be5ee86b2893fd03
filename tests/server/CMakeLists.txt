# Integration tests of `pkbarrier serve`: a real server on 127.0.0.1:0 in-process, a real
# httplib::Client (and raw sockets for what a client library will not send).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkb_add_test(server_test SOURCES server_test.cc unit_test.cc
  LIBS pkbarrier::server PkgConfig::HTTPLIB LABELS server)
