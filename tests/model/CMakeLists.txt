dynkern_test(test_model test_fit.cpp test_fit_progress.cpp test_model_io.cpp test_model_format.cpp test_hostile.cpp test_lowrank_model.cpp test_sparse_lowrank_model.cpp test_variance.cpp test_mean_variance.cpp)
target_compile_definitions(test_model PRIVATE DYNKERN_FIXTURE_DIR="${PROJECT_SOURCE_DIR}/tests/fixtures")
# Its own binary: it replaces operator new, malloc, pthread_mutex_lock and
# GOMP_parallel with counting versions (the real-time checks).
dynkern_test(test_predictor test_predictor.cpp)
# Its replacements run before the sanitizer runtime has started its threads'
# state: uninstrumented, they abort ASan's start-up (asan_posix.cpp
# "tsd_key_inited"), so in the sanitizer build this test's own code is
# instrumented too.
target_link_libraries(test_predictor PRIVATE dynkern_sanitize)
dynkern_test(test_rigid_body_part test_rigid_body_part.cpp test_joint_mean.cpp)
