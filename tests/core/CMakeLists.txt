dynkern_test(test_core_random test_random.cpp)
