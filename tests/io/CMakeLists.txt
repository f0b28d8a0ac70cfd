dynkern_test(test_csv test_csv.cpp)
