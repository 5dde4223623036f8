// calibration.png: success rate (y, 0..1) against score bin (x, ten bins
// over [0, 1]), one line per metric through the bins that hold trials, each
// point labelled with its trial count.
#include <string>
#include <vector>

#include "graspmap/io/png_canvas.hpp"
#include "graspmap/plan/trial_outputs.hpp"
#include "graspmap/sim/trial_statistics.hpp"

namespace graspmap {

namespace calibration_chart_internal {

using io::Canvas;
using io::Rgb;

// One colour for each of the seven built-in metrics and one more.
const Rgb kColours[] = {{31, 119, 180}, {214, 39, 40},   {44, 160, 44},  {148, 103, 189},
                        {255, 127, 14}, {23, 190, 207},  {140, 86, 75},  {127, 127, 127}};
constexpr size_t kColourCount = sizeof(kColours) / sizeof(kColours[0]);
const Rgb kInk{30, 30, 30}, kGrid{220, 220, 220};

struct Plot {
  int x0 = 70, y0 = 40, x1 = 600, y1 = 380;  // the axes' box, pixels
  double x(double score) const { return x0 + score * (x1 - x0); }
  double y(double rate) const { return y1 - rate * (y1 - y0); }
};

void axes(Canvas& c, const Plot& p) {
  for (int t = 0; t <= 10; ++t) {
    c.line(p.x(t / 10.0), p.y0, p.x(t / 10.0), p.y1, kGrid);
    c.line(p.x0, p.y(t / 10.0), p.x1, p.y(t / 10.0), kGrid);
  }
  c.line(p.x0, p.y1, p.x1, p.y1, kInk, 2);
  c.line(p.x0, p.y0, p.x0, p.y1, kInk, 2);
  for (int t = 0; t <= 10; t += 2) {
    const std::string v = t == 10 ? "1" : "0." + std::to_string(t);
    c.text(int(p.x(t / 10.0)) - c.text_width(v, 1) / 2, p.y1 + 8, v, kInk, 1);
    c.text(p.x0 - 8 - c.text_width(v, 1), int(p.y(t / 10.0)) - 3, v, kInk, 1);
  }
  c.text(p.x0, 12, "SUCCESS RATE PER SCORE BIN (TRIALS AT EACH POINT)", kInk, 2);
  c.text((p.x0 + p.x1) / 2 - c.text_width("SCORE", 1) / 2, p.y1 + 24, "SCORE", kInk, 1);
}

void metric_line(Canvas& c, const Plot& p, const std::vector<sim::ScoreBin>& bins, Rgb colour) {
  bool have = false;
  double px = 0, py = 0;
  for (const sim::ScoreBin& b : bins) {
    if (b.trials == 0) continue;
    const double x = p.x((b.lo + b.hi) / 2), y = p.y(double(b.successes) / double(b.trials));
    if (have) c.line(px, py, x, y, colour, 2);
    c.rect(int(x) - 2, int(y) - 2, int(x) + 2, int(y) + 2, colour);
    c.text(int(x) + 4, int(y) - 10, std::to_string(b.trials), colour, 1);
    have = true, px = x, py = y;
  }
}

}  // namespace calibration_chart_internal

std::string encode_calibration_png(const SimulateResult& s) {
  using namespace calibration_chart_internal;
  const std::vector<SelectedMetric>& metrics = s.plan.prepared->metrics;
  Canvas c(880, 420);
  const Plot p;
  axes(c, p);
  std::vector<bool> success;
  for (const SimulatedTrial& t : s.trials) success.push_back(t.result.success);
  for (size_t m = 0; m < metrics.size(); ++m) {
    std::vector<double> scores;
    for (const SimulatedTrial& t : s.trials) scores.push_back(t.scores[m]);
    const Rgb colour = kColours[m % kColourCount];
    metric_line(c, p, sim::score_bins(scores, success), colour);
    c.rect(p.x1 + 20, p.y0 + 20 * int(m), p.x1 + 32, p.y0 + 20 * int(m) + 8, colour);
    c.text(p.x1 + 38, p.y0 + 20 * int(m), metrics[m].name, kInk, 1);
  }
  return c.png();
}

}  // namespace graspmap
