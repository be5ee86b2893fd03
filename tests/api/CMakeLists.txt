# Unit tests of pkbarrier::api: JSON parsing limits, validation, canonical form,
# serialisation guards, and RunAnalysis on small in-process requests.
pkb_add_test(api_json_test SOURCES json_document_test.cc json_output_test.cc
  LIBS pkbarrier::api LABELS api)
pkb_add_test(api_request_test SOURCES request_test.cc LIBS pkbarrier::api LABELS api)
pkb_add_test(api_analysis_test SOURCES analysis_test.cc LIBS pkbarrier::api LABELS api)
pkb_add_test(api_capture_kinds_test SOURCES capture_kinds_test.cc LIBS pkbarrier::api LABELS api)
pkb_add_test(api_openapi_test SOURCES openapi_test.cc LIBS pkbarrier::api LABELS api)
pkb_add_test(api_digest_test SOURCES digest_test.cc LIBS pkbarrier::api LABELS api)
pkb_add_test(api_vv_test SOURCES vv_test.cc LIBS pkbarrier::api LABELS api)
pkb_add_test(api_batch_test SOURCES batch_test.cc LIBS pkbarrier::api LABELS api)
pkb_add_test(api_intermediate_codec_test SOURCES intermediate_codec_test.cc LIBS pkbarrier::api LABELS api)
pkb_add_test(api_cost_test SOURCES cost_test.cc LIBS pkbarrier::api LABELS api)
target_compile_definitions(api_cost_test PRIVATE PKB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
pkb_add_test(api_summary_test SOURCES summary_test.cc LIBS pkbarrier::api LABELS api)
# The exports (NetCDF, PLY, VTK; api/exports.h): read back with the netCDF C API
# (pkg-config netcdf, Debian libnetcdf-dev) and `ncdump -h` (netcdf-bin).
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET netcdf)
pkb_add_test(api_exports_test SOURCES exports_test.cc LIBS pkbarrier::api PkgConfig::NETCDF LABELS api)
