set(_robot_sources dataset.cpp random_robot.cpp range.cpp rnea.cpp robot.cpp robot_json.cpp sampling.cpp)
target_sources(dynkern_robot PRIVATE ${_robot_sources})
target_link_libraries(dynkern_robot PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
# Simulated data must not depend on FMA availability (docs/design.md, Determinism).
target_compile_options(dynkern_robot PRIVATE -ffp-contract=off)
