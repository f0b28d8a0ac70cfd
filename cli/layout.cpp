#include "layout.hpp"

#include "dynkern/core/error.hpp"

namespace dynkern::cli {

namespace {

// "N = 3 joints" or "d = 4 inputs and k = 2 outputs".
std::string shape_of(bool general, Index inputs, Index outputs) {
  if (!general) return "N = " + std::to_string(outputs) + " joints";
  return "d = " + std::to_string(inputs) + " inputs" +
         (outputs > 0 ? " and k = " + std::to_string(outputs) + " outputs" : std::string());
}

}  // namespace

std::string output_column(bool general, int j) { return (general ? "y" : "tau") + std::to_string(j + 1); }

std::vector<std::string> output_header(const Model& model) {
  std::vector<std::string> header;
  for (int j = 0; j < model.dof; ++j) header.push_back(output_column(model.inputs > 0, j));
  return header;
}

void check_kernel_fits_layout(const Dataset& train, const std::string& kernel, bool ignore_q, const std::string& path) {
  if (!train.general()) return;
  const std::string general = path + " has general columns x1..xd,y1..yk (only --kernel rbf fits general data)";
  if (kernel != "rbf") {
    throw InvalidArgument("--kernel " + kernel + " needs the robot layout q1..qN,qd1..qdN,qdd1..qddN,tau1..tauN; " + general);
  }
  if (ignore_q) throw InvalidArgument("--ignore-q needs the robot layout q1..qN,qd1..qdN,qdd1..qddN,tau1..tauN; " + general);
}

void check_data_fits_model(const Model& model, const Dataset& data, const std::string& data_path,
                           const std::string& model_path) {
  const bool general = model.inputs > 0;
  const bool same = general == data.general() && data.X.cols() == model.input_count() &&
                    (!data.has_tau() || data.tau.cols() == model.dof);
  if (same) return;
  throw DataError(data_path + ": " + shape_of(data.general(), data.X.cols(), data.general() ? data.tau.cols() : data.dof) +
                  ", but the model " + model_path + " has " + shape_of(general, model.input_count(), model.dof));
}

}  // namespace dynkern::cli
