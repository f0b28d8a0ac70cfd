// libFuzzer target of the model loader. The first byte chooses the entry:
//   even: parse_model on the rest (a whole file: magic, header, checksum);
//   odd:  parse_model_payload(kModelFormatVersion, rest), the description
//         parser behind the checksum (mutating a whole file almost always
//         breaks the checksum).
// Contract checked: the loader returns a model or throws DataError — any
// other exception, crash, leak or sanitizer report is a bug. A model that
// loads must also set up a Predictor and predict one sample, and, when it has
// its variance, the standard deviation by the Predictor and the batch path.
// Seed corpus: tests/fuzz/corpus/model/ (the format-1 fixtures in both modes,
// and format-2 models with variance records of every part kind: *-variance).
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "dynkern/core/error.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/model/model_io.hpp"
#include "dynkern/model/predictor.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  dynkern::set_num_threads(1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    const dynkern::Model model =
        (data[0] & 1) ? dynkern::parse_model_payload(dynkern::kModelFormatVersion, bytes, "fuzz")
                      : dynkern::parse_model(bytes, "fuzz");
    dynkern::Predictor predictor(model);
    std::vector<double> x(static_cast<std::size_t>(predictor.input_size()), 0.5);
    std::vector<double> tau(static_cast<std::size_t>(predictor.dof()));
    std::vector<double> sd(static_cast<std::size_t>(predictor.dof()));
    (void)predictor.predict(x.data(), tau.data());
    if (model.has_variance()) {
      (void)predictor.predict(x.data(), tau.data(), sd.data());
      (void)model.predict_with_std(Eigen::Map<const dynkern::Matrix>(x.data(), 1, predictor.input_size()));
    }
  } catch (const dynkern::DataError&) {
  }
  return 0;
}
