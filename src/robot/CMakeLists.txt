set(_robot_sources dataset.cpp parameters.cpp random_robot.cpp range.cpp regressor.cpp rnea.cpp robot.cpp robot_file.cpp
    robot_json.cpp robot_urdf.cpp robot_urdf_writer.cpp sampling.cpp)
target_sources(dynkern PRIVATE ${_robot_sources})
# URDF files are read with urdfdom (Debian's liburdfdom-dev; TinyXML and
# console_bridge come with it): private, never in the public headers.
find_package(urdfdom REQUIRED)
target_link_libraries(dynkern PRIVATE urdfdom::urdfdom_model)
# Simulated data must not depend on FMA availability (docs/design.md, Determinism).
list(TRANSFORM _robot_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set_source_files_properties(${_robot_sources} TARGET_DIRECTORY dynkern PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
