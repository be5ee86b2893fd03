include(GoogleTest)

# pkb_add_test(NAME SOURCES... [LIBS libs...] [LABELS labels...])
# One GoogleTest executable per concept; tests are discovered so ctest lists each case.
function(pkb_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main pkb_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  # Everything a test reads lives in the repository (tests/data, with its source noted).
  target_compile_definitions(${name} PRIVATE PKB_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
endfunction()

add_subdirectory(support)
add_subdirectory(core)
if(PKB_BUILD_API AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/api/CMakeLists.txt)
  add_subdirectory(api)
endif()
if(PKB_BUILD_API AND PKB_BUILD_SERVER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()
if(PKB_BUILD_API AND PKB_BUILD_SERVER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()
if(PKB_BUILD_API AND PKB_BUILD_SERVER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hostile/CMakeLists.txt)
  add_subdirectory(hostile)
endif()

# The layering (docs/ARCHITECTURE.md): server -> api -> core, checked on the includes.
add_test(NAME Architecture.LayersPointOneWay
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/architecture/layers.cmake)
set_tests_properties(Architecture.LayersPointOneWay PROPERTIES LABELS "architecture")
# docs/ARCHITECTURE.md's component diagram is the one the code draws (tools/architecture_diagram.py).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME Architecture.DiagramIsCurrent
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/architecture_diagram.py --check)
  set_tests_properties(Architecture.DiagramIsCurrent PROPERTIES LABELS "architecture")
else()
  message(WARNING "python3 not found: Architecture.DiagramIsCurrent is not registered (tools/install_deps.sh installs it)")
endif()
