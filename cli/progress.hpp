#pragma once
// A progress line on stderr: a bar with elapsed time and ETA, redrawn in place
// on a terminal; on a pipe or file, one line per 10% so logs stay readable.

#include <string>

#include "common.hpp"

namespace dynkern::cli {

class Progress {
 public:
  explicit Progress(std::string label);
  /// Reports `done` of `total` units.
  void update(long done, long total);
  /// Ends the line (on a terminal).
  void finish();

 private:
  std::string label_;
  Stopwatch clock_;
  bool tty_;
  int last_decile_ = -1;
  double last_draw_ = -1.0;
  bool drawn_ = false;
};

}  // namespace dynkern::cli
