# Parametric identification against the closed-form planar arm (planar_arm.hpp)
# and, through the robot module's regressor, simulated robots.
dynkern_test(test_identification test_parameters.cpp test_base_parameters.cpp test_least_squares.cpp
             test_parameter_fit.cpp test_identify.cpp)
target_compile_definitions(test_identification PRIVATE DYNKERN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
