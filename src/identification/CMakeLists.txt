# Parametric identification (docs/identification.md): base parameters, least
# squares, the physically consistent fit (ADMM completion, barrier method).
target_sources(dynkern PRIVATE parameters.cpp normal_equations.cpp base_parameters.cpp least_squares.cpp admm.cpp
                               barrier.cpp consistent_fit.cpp parameter_fit.cpp)
