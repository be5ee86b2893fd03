# pkbarrier::core — the numerics. Links Eigen (public: it appears in headers) and
# SUNDIALS (private: kept behind the .cc files). No HTTP, JSON or logging here.
add_library(pkbarrier_core
  src/status.cc
  src/aircraft.cc
  src/target.cc
  src/game.cc
  src/root_finding.cc
  src/endpoints.cc
  src/trajectory.cc
  src/backward.cc
  src/cvode_session.cc
  src/dispersal.cc
  src/partition.cc
  # The variable-velocity game (thesis ch. VI): its own dynamics, integrator arcs and
  # dispersal search; the rest of its concepts are shared with the CV files above.
  src/vv/game.cc
  src/vv/backward.cc
  src/vv/dispersal.cc
  src/vv/continuation.cc
  src/vv/partition.cc
  src/levelset/grid.cc
  src/levelset/derivatives.cc
  src/levelset/hamiltonian.cc
  src/levelset/cv_game_hamiltonian.cc
  src/levelset/vv_game_hamiltonian.cc
  src/levelset/numerical_hamiltonian.cc
  src/levelset/time_integration.cc
  src/levelset/slab_pool.cc
  src/levelset/level_set_options.cc
  src/levelset/lax_friedrichs_rhs.cc
  src/levelset/level_set_solver.cc
  src/capture/capture_target.cc
  src/capture/capture_region.cc
  src/capture/vv_capture_region.cc
  src/capture/isosurface.cc
  src/capture/engagement.cc
)
add_library(pkbarrier::core ALIAS pkbarrier_core)
target_include_directories(pkbarrier_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The private headers of src/ (cvode_session.h, bracketing.h, …) for the sources in its
# subfolders (src/vv/, src/levelset/).
target_include_directories(pkbarrier_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(pkbarrier_core PUBLIC cxx_std_17)
# The level-set kernels are compiled for AVX-512, AVX2 and baseline x86-64 alike
# (levelset/simd_clones.h); AVX-512 brings FMA, which GCC would contract a·b + c into. Off, so
# that every clone rounds as the baseline does: the same results on every machine.
set_source_files_properties(
  src/levelset/derivatives.cc src/levelset/cv_game_hamiltonian.cc src/levelset/vv_game_hamiltonian.cc
  src/levelset/lax_friedrichs_rhs.cc src/levelset/level_set_solver.cc
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_link_libraries(pkbarrier_core
  PUBLIC Eigen3::Eigen
  PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial pkb_warnings)
