// Uses the installed dynkern::core layer alone (no simulator, no experiment):
// fit a model on data made here, predict with the batch and real-time paths.
#include <dynkern/model/fit.hpp>
#include <dynkern/model/predictor.hpp>

#include <cmath>
#include <cstdio>

int main() {
  try {
    dynkern::Dataset data;
    data.dof = 1;
    data.X = dynkern::Matrix::NullaryExpr(60, 3, [](dynkern::Index i, dynkern::Index j) {
      return std::sin(0.3 * static_cast<double>(i) + static_cast<double>(j));
    });
    data.tau = data.X.col(0).array().sin().matrix() + 0.5 * data.X.col(2);
    dynkern::FitOptions fit;
    dynkern::KernelParams kernel;
    kernel.type = dynkern::KernelType::Rbfs;
    kernel.dof = 1;
    kernel.sigma = 1.0;
    fit.joints = {{kernel, 1e-6}};
    const dynkern::FitResult r = dynkern::fit_model(data, fit);
    if (r.status != dynkern::Status::Successful) {
      std::printf("core consumer: fit failed: %s\n", r.message.c_str());
      return 1;
    }
    dynkern::Predictor predictor(r.model);
    const dynkern::Matrix batch = r.model.predict(data.X);
    double worst = 0.0;
    for (dynkern::Index i = 0; i < data.X.rows(); ++i) {
      const dynkern::Vector x = data.X.row(i).transpose();
      double tau = 0.0;
      if (predictor.predict(x.data(), &tau) != dynkern::Status::Successful) return 1;
      worst = std::fmax(worst, std::fabs(tau - batch(i, 0)));
    }
    if (!(worst < 1e-9)) return 1;
    std::printf("core consumer: ok\n");
    return 0;
  } catch (const std::exception& e) {
    std::printf("core consumer: error: %s\n", e.what());
    return 1;
  }
}
