// A complete dynkern program: load a data set, cross-validate the
// hyper-parameters, fit, save the model, load it back, and predict sample by
// sample as a 1 kHz control loop would. docs/api.md walks through it.
//
//   train_and_predict train.csv test.csv model.dkm
//
// train.csv: q1..qN, qd1..qdN, qdd1..qddN, tau1..tauN; test.csv the same
// columns (tau optional). Exits 0 on success, 1 on any failure (the test
// suite runs it: tests/CMakeLists.txt "example_train_and_predict").
#include <dynkern/dynkern.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s train.csv test.csv model.dkm\n", argv[0]);
    return 1;
  }
  try {
    // 1. Data: CSV files with the canonical columns (docs/guide.md).
    const dynkern::Dataset train = dynkern::read_dataset_csv(argv[1], dynkern::TauColumns::Required);
    const dynkern::Dataset test = dynkern::read_dataset_csv(argv[2]);
    if (test.dof != train.dof) {
      std::fprintf(stderr, "test set has %d joints, training set %d\n", test.dof, train.dof);
      return 1;
    }
    std::printf("training: %lld samples, N = %d; test: %lld samples\n", static_cast<long long>(train.size()),
                train.dof, static_cast<long long>(test.size()));

    // 2. Cross-validate the structured rbfs kernel (σ and λ per joint, on the
    //    default grids), with and without joint 1's angle, then refit each
    //    joint on all training rows with its chosen parameters.
    dynkern::CvOptions cv;
    cv.kernel = dynkern::KernelType::Rbfs;
    cv.folds = 3;
    cv.seed = 1;
    cv.ignore_q_options = {{}, {1}};
    dynkern::FitOptions fit;
    fit.scale_inputs = true;          // q̇, q̈ divided by their training std
    fit.standardize_targets = true;   // (τ − mean)/std per joint
    fit.solver = dynkern::SolverKind::Exact;
    const dynkern::FitResult fitted = dynkern::fit_model_cv(train, cv, fit);
    if (fitted.status != dynkern::Status::Successful) {  // numerical failure is a status, not an exception
      std::fprintf(stderr, "fit failed: %s (%s)\n", dynkern::to_string(fitted.status), fitted.message.c_str());
      return 1;
    }
    for (const dynkern::ExpansionPart* part : fitted.model.parts_of<dynkern::ExpansionPart>()) {
      const dynkern::KernelParams& k = part->kernel.params();
      for (std::size_t j = 0; j < part->joints.size(); ++j) {
        std::printf("joint %d: sigma = %g, lambda = %g, q1 %s\n", part->joints[j] + 1, k.sigma, part->lambda[j],
                    k.ignore_q.empty() ? "used" : "ignored");
      }
    }

    // 3. Save (atomically) and load back: the file is all a controller needs.
    dynkern::save_model(argv[3], fitted.model);
    const dynkern::Model model = dynkern::load_model(argv[3]);

    // 4. Real-time prediction: set up once (allocates), then predict one
    //    sample at a time: no allocation, lock, exception or thread.
    dynkern::Predictor predictor(model);
    const int N = predictor.dof();
    std::vector<double> x(static_cast<std::size_t>(3 * N));
    std::vector<double> tau(static_cast<std::size_t>(N));
    dynkern::Matrix online(test.size(), N);
    double worst_us = 0.0;
    for (dynkern::Index i = 0; i < test.size(); ++i) {
      for (int c = 0; c < 3 * N; ++c) x[static_cast<std::size_t>(c)] = test.X(i, c);  // "read the sensors"
      const auto t0 = std::chrono::steady_clock::now();
      const dynkern::Status s = predictor.predict(x, tau);
      const auto t1 = std::chrono::steady_clock::now();
      if (s != dynkern::Status::Successful) {
        std::fprintf(stderr, "sample %lld: %s\n", static_cast<long long>(i), dynkern::to_string(s));
        return 1;
      }
      worst_us = std::max(worst_us, std::chrono::duration<double, std::micro>(t1 - t0).count());
      for (int j = 0; j < N; ++j) online(i, j) = tau[static_cast<std::size_t>(j)];
    }
    std::printf("predicted %lld samples one by one, slowest %.1f us (%lld centres)\n",
                static_cast<long long>(test.size()), worst_us, static_cast<long long>(predictor.centre_count()));

    // 5. The batch path must agree with the one-sample path.
    const dynkern::Matrix batch = model.predict(test.X);
    const double scale = 1.0 + batch.cwiseAbs().maxCoeff();
    const double gap = (batch - online).cwiseAbs().maxCoeff();
    std::printf("largest |batch - one-sample| = %.3g\n", gap);
    if (!(gap <= 1e-9 * scale)) {
      std::fprintf(stderr, "batch and one-sample predictions differ\n");
      return 1;
    }
    if (test.has_tau()) {
      const dynkern::ErrorSummary e = dynkern::prediction_errors(online, test.tau);
      for (int j = 0; j < N; ++j) std::printf("tau%d: rms error %.4g\n", j + 1, e.rms(j));
      std::printf("all: rms error %.4g\n", e.rms_all);
    }
    return 0;
  } catch (const dynkern::InvalidArgument& e) {  // bad input or file content (DataError)
    std::fprintf(stderr, "invalid input: %s\n", e.what());
  } catch (const dynkern::IoError& e) {  // unreadable or unwritable file
    std::fprintf(stderr, "i/o error: %s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
  }
  return 1;
}
