# The layering of docs/ARCHITECTURE.md, checked on the sources (cmake -DROOT=<repo> -P layers.cmake):
# dependencies point one way, server -> api -> core, and each layer includes only what it
# links. A violation prints the file, the line and the rule, and fails the test.
cmake_minimum_required(VERSION 3.16)
if(NOT ROOT)
  message(FATAL_ERROR "usage: cmake -DROOT=<repository> -P layers.cmake")
endif()

set(violations 0)
# check(<glob> <forbidden include regex> <rule>)
function(check pattern forbidden rule)
  file(GLOB_RECURSE files ${ROOT}/${pattern})
  foreach(f IN LISTS files)
    file(STRINGS ${f} lines REGEX "^[ \t]*#[ \t]*include")
    foreach(line IN LISTS lines)
      if(line MATCHES "${forbidden}")
        file(RELATIVE_PATH rel ${ROOT} ${f})
        message(SEND_ERROR "${rel}: ${line}\n  rule: ${rule}")
        math(EXPR n "${violations} + 1")
        set(violations ${n} PARENT_SCOPE)
      endif()
    endforeach()
  endforeach()
endfunction()

# core/ is the numerics: Eigen and SUNDIALS only, nothing of api/ or server/.
check("core/*.[ch]*" "pkbarrier/api/|nlohmann|httplib|spdlog|prometheus|CLI/|openssl"
      "core/ includes no JSON, HTTP, logging, metrics or api header")
# SUNDIALS stays behind core's .cc files (DESIGN.md).
check("core/include/*.h" "sundials|cvode|nvector" "no SUNDIALS type in a public core header")
# netCDF-C stays behind api/src/netcdf_export.cc (docs/DEPENDENCIES.md): no netCDF type in a
# public api header, and nothing else of api/ or server/ includes it.
check("api/include/*.h" "netcdf" "no netCDF type in a public api header")
check("server/*.[ch]*" "netcdf" "server/ reaches netCDF through api/exports.h only")
# api/ is the contract: core and nlohmann-json (and libcrypto, netCDF-C), nothing of server/.
check("api/*.[ch]*" "httplib|spdlog|prometheus|CLI/|analysis_service|http_server|routes/|problems\\.h"
      "api/ includes no HTTP, logging, metrics, flags or server header")

if(violations GREATER 0)
  message(FATAL_ERROR "${violations} layering violation(s)")
endif()
message(STATUS "layers: core -> (Eigen, SUNDIALS); api -> core; server -> api, core: no include points back up")
