# Parametric identification (docs/identification.md): base parameters, least
# squares, the physically consistent fit (ADMM completion, barrier method),
# identification of a robot from a data set and its JSON report.
target_sources(dynkern_robot PRIVATE parameters.cpp normal_equations.cpp base_parameters.cpp least_squares.cpp admm.cpp
                               barrier.cpp boundary.cpp consistent_fit.cpp parameter_fit.cpp identify.cpp mean_settings.cpp report.cpp)
