dynkern_test(test_selection test_folds.cpp test_lambda_path.cpp test_cv.cpp test_cv_driver.cpp test_invariance.cpp)
# test_invariance.cpp checks the invariance on simulated robots.
target_link_libraries(test_selection PRIVATE dynkern::robot)
