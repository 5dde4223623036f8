// A progress bar on stderr when it is a terminal: candidates done, rate, time
// left. Silent otherwise and under --quiet.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>

namespace graspmap::app {

class ProgressBar {
 public:
  // `unit`: what is counted, as the bar names it.
  explicit ProgressBar(bool enabled, const char* unit = "candidates")
      : enabled_(enabled), unit_(unit), t0_(std::chrono::steady_clock::now()) {}
  void update(uint64_t done, uint64_t total) {
    if (!enabled_ || total == 0) return;
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    double rate = s > 0 ? double(done) / s : 0;
    double left = rate > 0 ? double(total - done) / rate : 0;
    int width = 30, fill = int(width * double(done) / double(total));
    char bar[64];
    for (int i = 0; i < width; ++i) bar[i] = i < fill ? '#' : '.';
    bar[width] = 0;
    std::fprintf(stderr, "\r[%s] %llu/%llu %s  %.0f/s  %.0fs left ", bar,
                 (unsigned long long)done, (unsigned long long)total, unit_, rate, left);
    if (done >= total) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  const char* unit_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace graspmap::app
