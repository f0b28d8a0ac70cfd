# The model (a list of parts; each kind in parts/), its file, the real-time
# predictor, and the solver strategies behind fit_model and the CV driver
# (solvers/: one file per solver, listed in solver.cpp).
target_sources(dynkern_core PRIVATE fit.cpp model.cpp model_io.cpp model_io_detail.cpp scaling.cpp predictor.cpp solver.cpp
                                    parts/expansion.cpp parts/features.cpp parts/sparse_lowrank.cpp parts/variance.cpp
                                    parts/rigid_body.cpp mean.cpp joint_mean.cpp
                                    solvers/common.cpp solvers/exact_solver.cpp solvers/nystrom_solver.cpp
                                    solvers/rff_solver.cpp solvers/sparse_lowrank_solver.cpp)
