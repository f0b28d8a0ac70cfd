dynkern_test(test_csv test_csv.cpp)
dynkern_test(test_duplicates test_duplicates.cpp)
dynkern_test(test_atomic_file test_atomic_file.cpp)
