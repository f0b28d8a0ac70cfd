target_sources(dynkern_experiment PRIVATE experiment.cpp)
target_link_libraries(dynkern_experiment PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
