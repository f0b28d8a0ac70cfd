#pragma once
// The adapter between the Python module and the library's fitting layer:
// `dynkern.KernelRidge`'s settings (the flags of `dynkern fit`, under their
// Python names) in, a fitted `Model` plus what cross-validation chose out.
// It is the only code of the module that knows `FitOptions`, `CvOptions`,
// `fit_model`, `fit_model_cv`, `PartSummary` and the part kinds of `Model`,
// so a change of the library's model / fit / CV layer changes this file pair
// and nothing else. No pybind11 here.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dynkern/core/progress.hpp"
#include "dynkern/core/types.hpp"
#include "dynkern/kernels/kernel.hpp"
#include "dynkern/model/model.hpp"
#include "dynkern/model/solver.hpp"
#include "dynkern/robot/robot.hpp"
#include "views.hpp"

namespace dynkern::python {

/// What `dynkern.KernelRidge` was constructed with, one field per keyword
/// (the `dynkern fit` flag of the same name; docs/python.md lists them).
/// Optional fields are "not given": the CLI's default applies.
struct FitSettings {
  std::string kernel = "rbf";
  std::string solver = "exact";
  std::optional<double> sigma;        ///< --sigma (under cv: fixes σ)
  std::optional<double> sigma_rbfs;   ///< --sigma-rbfs
  std::optional<double> delta;        ///< --delta
  std::vector<double> lam;            ///< --lambda: one value, one per joint, or (cv) the λ grid
  bool ignore_q_auto = false;         ///< --ignore-q auto
  std::vector<int> ignore_q;          ///< --ignore-q LIST (1-based)
  int cv = 0;                         ///< --cv K (0: no cross-validation)
  std::string cv_split = "auto";      ///< --cv-split
  std::vector<double> sigma_grid, sigma_rbfs_grid, delta_grid, lambda_grid, sigma_grid_median;
  std::optional<bool> scale_inputs;   ///< not given: on under cv (the CLI's default), off otherwise
  bool standardize_targets = false;
  std::uint64_t seed = 0;
  std::optional<long> rank;           ///< --rank (not given: 1000; refused with the exact solver)
  std::string centres = "uniform";
  long pivot_pool = 20000;
  std::string nystrom_formulation = "auto";
  std::string pol_features = "auto";
  std::optional<double> taper_radius;
  std::vector<double> taper_radius_grid;
  int taper_smoothness = 1;
  std::string sparse_factorization = "auto";
  double max_factor_mib = 8192.0;
  long tile_size = 128;
  std::string cholesky = "tiled";
  std::string lambda_path = "pcg";
  // The physics mean (--robot, --mean, --mean-terms, --mean-consistency, --mean-prior, --mean-fit).
  std::shared_ptr<RobotModel> robot;  ///< --robot (null: none); a dynkern.Robot or read from a file
  std::string robot_source;           ///< the robot's file for messages ("": a dynkern.Robot)
  std::string mean;                   ///< --mean: "" (none) or "rbd"
  std::optional<std::string> mean_terms, mean_consistency, mean_prior;  ///< not given: the CLI's defaults
  std::optional<std::string> mean_fit;  ///< --mean-fit: "joint" (not given: the default) or "backfit"
};

/// The hyper-parameters one joint (output) was fitted with.
struct JointChoice {
  KernelParams kernel;
  double lambda = 0.0;
  double taper_radius = 0.0;  ///< sparse + low-rank only (0 otherwise)
  bool has_kernel = true;     ///< false: the joint has only the physics mean (kernel='none')
};

/// One cross-validation candidate and its mean squared validation error per output.
struct CandidateRecord {
  JointChoice params;
  Vector mse;
};

/// What cross-validation searched and chose.
struct CvRecord {
  std::vector<CandidateRecord> candidates;
  std::vector<int> best;    ///< per output: index into `candidates`
  std::vector<int> folds;   ///< fold of each training sample
  std::string split;        ///< "random" or "contiguous" (auto resolved)
  std::string split_reason; ///< why (auto: the sequence test's numbers)
};

/// A fitted model and how it was obtained.
struct FitOutcome {
  Model model;
  std::optional<CvRecord> cv;  ///< when cross-validated
  bool scale_inputs = false;   ///< what was applied
  bool standardize_targets = false;
  std::vector<PartSummary> parts;  ///< what each part's solver did, in model order
  /// With mean='rbd': the identified parameters π (13N layout, `Identification::parameters`)
  /// and the mean's one-line summary (`describe_mean`, as `dynkern fit` prints it).
  std::optional<Vector> mean_parameters;
  std::string mean_summary;
};

/// A numerical failure (a status other than Successful, or cross-validation
/// in which every candidate failed): `dynkern.NumericalError` in Python.
class NumericalFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Fits `settings` to inputs X (n × 3N: q, q̇, q̈) and targets Y (n × N),
/// exactly as `dynkern fit` does with the corresponding flags on the same
/// data; when X does not have 3N columns, to general data (SPEC §9: X n × d,
/// Y n × k; kernel rbf only, as `dynkern fit` on an x1..xd,y1..yk file). Throws `InvalidArgument` for invalid settings or data (the messages
/// name the Python keywords), `NumericalFailure` for a numerical failure, and
/// whatever `progress` throws (called between the CV's configurations and
/// at the fit's step boundaries: `FitOptions::progress`). X and Y are copied once into the library's
/// data set (any layout; float32 widened). Long: call without the GIL.
FitOutcome fit(const FitSettings& settings, const StridedView& X, const StridedView& Y,
               const ProgressCallback& progress);

/// Per output joint, the hyper-parameters of the part of `model` predicting it.
std::vector<JointChoice> joint_choices(const Model& model);

}  // namespace dynkern::python
