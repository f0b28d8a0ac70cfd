dynkern_test(test_lowrank test_centres.cpp test_nystrom.cpp test_random_features.cpp)
