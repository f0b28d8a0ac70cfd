dynkern_test(test_selection test_folds.cpp test_lambda_path.cpp test_cv.cpp test_cv_driver.cpp test_invariance.cpp)
