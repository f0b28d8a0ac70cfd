# One binary for the io area's tests: CSV reading and writing, the duplicate
# search, atomic files.
dynkern_test(test_io test_csv.cpp test_duplicates.cpp test_atomic_file.cpp)
