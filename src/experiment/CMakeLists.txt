target_sources(dynkern_experiment PRIVATE experiment.cpp lanes.cpp report.cpp results_store.cpp robot_data.cpp unit.cpp)
target_link_libraries(dynkern_experiment PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
