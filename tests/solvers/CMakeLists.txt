dynkern_test(test_lowrank test_centres.cpp test_nystrom.cpp)
