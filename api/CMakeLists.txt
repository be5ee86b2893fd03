# pkbarrier::api — request/result types, JSON mapping, validation, the problem+json
# builder, the exports (NetCDF, PLY, VTK) and the schema/code version. Depends on core and
# nlohmann-json (both appear in public headers, hence PUBLIC). No HTTP and no CLI code
# here: server/ reuses all of it.

# The schema version is the version of the public JSON contract (requests and results);
# bump it on any incompatible change. The code version is the project version.
set(PKB_SCHEMA_VERSION "1")
set(PKB_CODE_VERSION "${PROJECT_VERSION}")
configure_file(src/version.h.in
  ${CMAKE_CURRENT_BINARY_DIR}/include-generated/pkbarrier/api/version.h @ONLY)

# The OpenAPI document (api/openapi/openapi.json) is embedded into the library at build
# time: embed_openapi.cmake writes it as raw string literals into a generated source
# (re-run whenever the document or the script changes).
set(PKB_OPENAPI_JSON ${CMAKE_CURRENT_SOURCE_DIR}/openapi/openapi.json)
set(PKB_OPENAPI_CC ${CMAKE_CURRENT_BINARY_DIR}/generated/openapi_document.cc)
add_custom_command(
  OUTPUT ${PKB_OPENAPI_CC}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PKB_OPENAPI_JSON} -DOUTPUT=${PKB_OPENAPI_CC}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/openapi/embed_openapi.cmake
  DEPENDS ${PKB_OPENAPI_JSON} ${CMAKE_CURRENT_SOURCE_DIR}/openapi/embed_openapi.cmake
  COMMENT "Embedding api/openapi/openapi.json"
  VERBATIM)

add_library(pkbarrier_api
  ${PKB_OPENAPI_CC}
  src/errors.cc
  src/json_document.cc
  src/json_output.cc
  src/violation.cc
  src/problem.cc
  src/digest.cc
  src/request.cc
  src/value_list.cc
  src/option_table.cc
  src/option_tables.cc
  src/read_game.cc
  src/read_kinds.cc
  src/capture_request.cc
  src/validation.cc
  src/canonical.cc
  src/resolved_analysis.cc
  src/intermediates.cc
  src/intermediate_codec.cc
  src/game_model.cc
  src/cost.cc
  src/result_json.cc
  src/endpoint_kinds.cc
  src/summary.cc
  src/capture_kinds.cc
  src/constant_velocity_model.cc
  src/variable_velocity_model.cc
  src/analysis.cc
  src/batch.cc
  src/exports.cc
  src/netcdf_export.cc
  src/mesh_export.cc
)
add_library(pkbarrier::api ALIAS pkbarrier_api)
target_include_directories(pkbarrier_api PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/include-generated)
target_compile_features(pkbarrier_api PUBLIC cxx_std_17)
# SHA-256 and base64 from OpenSSL's libcrypto (Debian libssl-dev; docs/DEPENDENCIES.md).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# NetCDF-C (Debian libnetcdf-dev, found through pkg-config `netcdf`, which also carries the
# HDF5 include path): the NetCDF-4 export of value functions (src/netcdf_export.cc,
# api/exports.h; docs/DEPENDENCIES.md). Its types stay in that file, so it is PRIVATE.
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET netcdf>=4.6.2)
target_link_libraries(pkbarrier_api
  PUBLIC pkbarrier::core nlohmann_json::nlohmann_json
  PRIVATE pkb_warnings OpenSSL::Crypto PkgConfig::NETCDF)
