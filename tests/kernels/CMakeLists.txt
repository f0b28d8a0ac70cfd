dynkern_test(test_kernels test_kernels.cpp)
