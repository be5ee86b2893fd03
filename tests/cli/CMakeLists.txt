# Tests that run the built `pkbarrier` executable as a subprocess: exit codes, stdout
# (result / problem JSON) and stderr, the golden results in tests/data, and `serve` as a
# process (SIGTERM with an operation in flight; plain sockets, no HTTP library).
# serve_help_test.cc reads ServerConfig (the settings every flag must cover) from the
# server library.
# exports_cli_test.cc reads the CLI's NetCDF exports back with the netCDF C API.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET netcdf)
pkb_add_test(cli_test SOURCES cli_test.cc golden_test.cc serve_test.cc serve_help_test.cc durable_serve_test.cc auth_serve_test.cc cluster_serve_test.cc exports_cli_test.cc cli_runner.cc
  LIBS pkbarrier::server nlohmann_json::nlohmann_json PkgConfig::NETCDF pkb_test_support util LABELS cli)
add_dependencies(cli_test pkbarrier)
target_compile_definitions(cli_test PRIVATE PKB_CLI_PATH="$<TARGET_FILE:pkbarrier>")
