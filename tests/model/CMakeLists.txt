dynkern_test(test_model test_fit.cpp test_model_io.cpp test_model_format.cpp test_hostile.cpp test_lowrank_model.cpp test_sparse_lowrank_model.cpp test_variance.cpp test_mean_variance.cpp)
target_compile_definitions(test_model PRIVATE DYNKERN_FIXTURE_DIR="${PROJECT_SOURCE_DIR}/tests/fixtures")
# Its own binary: it replaces operator new, malloc, pthread_mutex_lock and
# GOMP_parallel with counting versions (the real-time checks).
dynkern_test(test_predictor test_predictor.cpp)
dynkern_test(test_rigid_body_part test_rigid_body_part.cpp)
