dynkern_test(test_core_random test_random.cpp)
dynkern_test(test_core_metrics test_metrics.cpp)
dynkern_test(test_core_error test_error.cpp)
dynkern_test(test_core_resources test_resources.cpp)
