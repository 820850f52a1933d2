silhouette_test(core_test SOURCES status_test.cc stage_timer_test.cc DEPS silhouette_core)
