target_sources(dynkern PRIVATE fit.cpp model.cpp model_io.cpp scaling.cpp predictor.cpp)
