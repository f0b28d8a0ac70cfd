set(_robot_sources dataset.cpp parameters.cpp random_robot.cpp range.cpp regressor.cpp rnea.cpp robot.cpp robot_file.cpp
    robot_json.cpp robot_urdf.cpp robot_urdf_writer.cpp sampling.cpp)
target_sources(dynkern_robot PRIVATE ${_robot_sources})
target_link_libraries(dynkern_robot PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
# URDF files are read with urdfdom (Debian's liburdfdom-dev; TinyXML and
# console_bridge come with it): private, never in the public headers.
find_package(urdfdom REQUIRED)
target_link_libraries(dynkern_robot PRIVATE urdfdom::urdfdom_model)
# Simulated data must not depend on FMA availability (docs/design.md, Determinism).
target_compile_options(dynkern_robot PRIVATE -ffp-contract=off)
