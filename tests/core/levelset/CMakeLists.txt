# Oracle tests of the level-set solver (issue 4): core/include/pkbarrier/levelset/.
pkb_add_test(core_levelset_grid_test SOURCES grid_test.cc LIBS pkbarrier::core LABELS core)
pkb_add_test(core_levelset_derivatives_test SOURCES derivatives_test.cc LIBS pkbarrier::core LABELS core)
pkb_add_test(core_levelset_time_integration_test SOURCES time_integration_test.cc LIBS pkbarrier::core LABELS core)
pkb_add_test(core_levelset_hamiltonian_test SOURCES hamiltonian_test.cc LIBS pkbarrier::core LABELS core)
pkb_add_test(core_levelset_solver_test SOURCES level_set_solver_test.cc LIBS pkbarrier::core LABELS core)
pkb_add_test(core_levelset_merz_test SOURCES merz_air3d_test.cc LIBS pkbarrier::core LABELS core)
pkb_add_test(core_levelset_vv_hamiltonian_test SOURCES vv_game_hamiltonian_test.cc LIBS pkbarrier::core LABELS core)
