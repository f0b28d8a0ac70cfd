// Uses the installed dynkern: simulate, fit, save, load, predict in a loop.
#include <dynkern/dynkern.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>

int main() {
  try {
    const dynkern::RobotModel robot = dynkern::random_robot(2, 7);
    dynkern::SimulationOptions sim;
    const dynkern::SimulatedData data = dynkern::simulate(robot, 200, 1, dynkern::StateSampling{}, sim);

    dynkern::FitOptions fit;
    dynkern::KernelParams kernel;
    kernel.type = dynkern::KernelType::Pol;
    kernel.dof = 2;
    kernel.sigma = 1.0;
    fit.joints = {{kernel, 1e-8}};
    const dynkern::FitResult r = dynkern::fit_model(data.data, fit);
    if (r.status != dynkern::Status::Successful) {
      std::printf("consumer: fit failed: %s\n", r.message.c_str());
      return 1;
    }
    const auto path = std::filesystem::temp_directory_path() / "dynkern_consumer_model.dkm";
    dynkern::save_model(path.string(), r.model);
    const dynkern::Model model = dynkern::load_model(path.string());
    std::filesystem::remove(path);

    dynkern::Predictor predictor(model);
    const dynkern::Matrix test = dynkern::sample_states(2, 50, 99);
    const dynkern::Matrix batch = model.predict(test);
    double worst = 0.0;
    for (dynkern::Index i = 0; i < test.rows(); ++i) {
      const dynkern::Vector x = test.row(i).transpose();
      double tau[2];
      if (predictor.predict(x.data(), tau) != dynkern::Status::Successful) return 1;
      for (int j = 0; j < 2; ++j) worst = std::fmax(worst, std::fabs(tau[j] - batch(i, j)));
    }
    std::printf("dynkern %s: %d joints, %ld centres, max |predictor - batch| = %.3g\n", dynkern::kVersionString,
                model.dof, static_cast<long>(model.centre_count()), worst);
    if (!(worst < 1e-9)) return 1;
    std::printf("consumer: ok\n");
    return 0;
  } catch (const std::exception& e) {
    std::printf("consumer: error: %s\n", e.what());
    return 1;
  }
}
