dynkern_test(test_gram test_gram.cpp)
