#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace dynkern::cli {

namespace {
std::string format_duration(double s) {
  char buffer[32];
  if (s < 60) {
    std::snprintf(buffer, sizeof buffer, "%.1fs", s);
  } else if (s < 3600) {
    std::snprintf(buffer, sizeof buffer, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%dh%02dm", static_cast<int>(s) / 3600, (static_cast<int>(s) % 3600) / 60);
  }
  return buffer;
}
}  // namespace

Progress::Progress(std::string label) : label_(std::move(label)), tty_(::isatty(STDERR_FILENO) == 1) {}

void Progress::update(long done, long total) {
  if (total <= 0) return;
  const double fraction = std::clamp(static_cast<double>(done) / static_cast<double>(total), 0.0, 1.0);
  const double elapsed = clock_.seconds();
  const std::string eta = done > 0 ? format_duration(elapsed * (1.0 - fraction) / fraction) : "?";
  if (tty_) {
    if (done < total && elapsed - last_draw_ < 0.1) return;  // at most 10 redraws a second
    last_draw_ = elapsed;
    const int width = 30;
    const int filled = static_cast<int>(fraction * width);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r%s [%s] %3d%% %ld/%ld elapsed %s eta %s   ", label_.c_str(), bar.c_str(),
                 static_cast<int>(fraction * 100), done, total, format_duration(elapsed).c_str(), eta.c_str());
    drawn_ = true;
  } else {
    const int decile = static_cast<int>(fraction * 10);
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s %3d%% %ld/%ld elapsed %s eta %s\n", label_.c_str(), decile * 10, done, total,
                 format_duration(elapsed).c_str(), eta.c_str());
  }
  std::fflush(stderr);
}

void Progress::finish() {
  if (tty_ && drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

}  // namespace dynkern::cli
