dynkern_test(test_model test_fit.cpp test_model_io.cpp test_lowrank_model.cpp)
