# The capture-region game on the level-set solver (issue 4): core/include/pkbarrier/capture/.
pkb_add_test(core_capture_target_test SOURCES capture_target_test.cc LIBS pkbarrier::core LABELS core)
pkb_add_test(core_capture_isosurface_test SOURCES isosurface_test.cc LIBS pkbarrier::core LABELS core)
pkb_add_test(core_capture_region_test SOURCES capture_region_test.cc LIBS pkbarrier::core LABELS core)
pkb_add_test(core_capture_engagement_test SOURCES engagement_test.cc LIBS pkbarrier::core LABELS core)
pkb_add_test(core_capture_chapter5_test SOURCES chapter5_region_test.cc LIBS pkbarrier::core LABELS core)
pkb_add_test(core_capture_vv_region_test SOURCES vv_capture_region_test.cc LIBS pkbarrier::core LABELS core)
pkb_add_test(core_capture_vv_engagement_test SOURCES vv_engagement_test.cc LIBS pkbarrier::core LABELS core)
