set(_robot_sources dataset.cpp random_robot.cpp range.cpp rnea.cpp robot.cpp robot_json.cpp sampling.cpp)
target_sources(dynkern PRIVATE ${_robot_sources})
# Simulated data must not depend on FMA availability (docs/design.md, Determinism).
list(TRANSFORM _robot_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set_source_files_properties(${_robot_sources} TARGET_DIRECTORY dynkern PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
