// libFuzzer target of the data-set CSV reader (parse_dataset_csv). The first
// byte chooses TauColumns (even: Optional, odd: Required). Contract checked:
// a data set whose shape matches its header (robot q/qd/qdd[/tau] or general
// x/y columns), or a DataError — nothing else.
// Seed corpus: tests/fuzz/corpus/csv/.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "dynkern/core/error.hpp"
#include "dynkern/core/threads.hpp"
#include "dynkern/io/csv.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  dynkern::set_num_threads(1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const auto mode = (data[0] & 1) ? dynkern::TauColumns::Required : dynkern::TauColumns::Optional;
  try {
    const dynkern::Dataset d = dynkern::parse_dataset_csv(text, "fuzz", mode);
    // Robot rows: n × 3N inputs and n × N torques; general rows (dof 0):
    // n × d inputs and n × k outputs, d, k ≥ 1.
    const bool shape = d.general() ? d.X.cols() >= 1 : d.dof >= 1 && d.X.cols() == 3 * d.dof;
    const bool ok = shape && d.size() >= 1 && d.X.allFinite() &&
                    (!d.has_tau() || (d.tau.rows() == d.size() && d.tau.cols() == d.outputs() && d.tau.allFinite())) &&
                    (mode == dynkern::TauColumns::Optional || d.has_tau());
    if (!ok) std::abort();  // a malformed data set returned as valid
  } catch (const dynkern::DataError&) {
  }
  return 0;
}
