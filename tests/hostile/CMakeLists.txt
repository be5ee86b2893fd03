# The hostile-input suite (issue 12): each test starts the real `pkbarrier serve`
# (tests/support/serve_process.h) and replays an abuse against it over plain sockets,
# asserting the corrected behaviour and, where the issue names memory, the process's
# peak RSS from /proc. Run by CI with the rest of ctest (label hostile).
pkb_add_test(hostile_test SOURCES connections_test.cc LIBS pkb_test_support nlohmann_json::nlohmann_json
  LABELS hostile)
add_dependencies(hostile_test pkbarrier)
target_compile_definitions(hostile_test PRIVATE PKB_CLI_PATH="$<TARGET_FILE:pkbarrier>")
