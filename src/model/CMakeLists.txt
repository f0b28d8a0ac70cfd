target_sources(dynkern_core PRIVATE fit.cpp model.cpp model_io.cpp scaling.cpp predictor.cpp)
