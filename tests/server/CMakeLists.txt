# Integration tests of `pkbarrier serve`: a real server on 127.0.0.1:0 in-process, a real
# httplib::Client (and raw sockets for what a client library will not send,
# tests/support); one file per subject, the shared test server in test_server.h.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# exports_test.cc reads the NetCDF exports back with the netCDF C API.
pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET netcdf)
pkb_add_test(server_test
  SOURCES analyses_test.cc auth_test.cc operations_test.cc cancel_test.cc batches_test.cc http_test.cc protocol_test.cc
          cache_reuse_test.cc metrics_test.cc unit_test.cc connection_unit_test.cc exports_test.cc
  LIBS pkbarrier::server PkgConfig::HTTPLIB PkgConfig::NETCDF pkb_test_support LABELS server)
# The SQLite durable store (server/src/store/), no HTTP: its own executable, as it forks.
pkb_add_test(sqlite_store_test SOURCES sqlite_store_test.cc LIBS pkbarrier::server pkb_test_support LABELS server)
# The journal and the durable result cache over a real SQLite file (no HTTP).
pkb_add_test(durable_store_test SOURCES durable_store_test.cc LIBS pkbarrier::server pkb_test_support LABELS server)
# The distributed store's Redis layer against a real redis-server (no HTTP).
pkb_add_test(redis_store_test SOURCES redis_store_test.cc LIBS pkbarrier::server pkb_test_support LABELS server)
