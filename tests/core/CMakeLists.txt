# One binary for the core area's tests (one compile of GoogleTest's templates
# instead of one per file).
dynkern_test(test_core test_random.cpp test_metrics.cpp test_error.cpp test_resources.cpp test_symmetric_eigen.cpp)
