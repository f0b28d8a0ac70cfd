# KDL (Debian's liborocos-kdl-dev) is a reference for the tests only, never
# linked into the library.
find_package(orocos_kdl REQUIRED)

dynkern_test(test_robot_rnea test_rnea.cpp)
target_compile_definitions(test_robot_rnea PRIVATE DYNKERN_TEST_WITH_KDL)
target_include_directories(test_robot_rnea SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(test_robot_rnea PRIVATE ${orocos_kdl_LIBRARIES})

# The robot's tests without a reference library or flags of their own, in one
# binary (one compile of GoogleTest's and Eigen's templates instead of seven).
dynkern_test(test_robot test_random_robot.cpp test_robot_model.cpp test_robot_json.cpp test_sampling.cpp
             test_dataset.cpp test_pol_end_to_end.cpp test_regressor.cpp)
target_link_libraries(test_robot PRIVATE nlohmann_json::nlohmann_json)

# White-box test of the private trig kernels: compiled like src/robot/.
dynkern_test(test_robot_trig test_trig.cpp)
target_compile_options(test_robot_trig PRIVATE -ffp-contract=off)

# URDF robots against KDL built from the same file by kdl_parser
# (libkdl-parser-dev). Its CMake config pulls in ROS 2's ament, so the
# libraries are linked by name and the headers found on the default path.
dynkern_test(test_robot_urdf test_urdf.cpp)
target_include_directories(test_robot_urdf SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(test_robot_urdf PRIVATE ${orocos_kdl_LIBRARIES} kdl_parser urdf urdfdom_model tinyxml tinyxml2)
target_compile_definitions(test_robot_urdf PRIVATE DYNKERN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
