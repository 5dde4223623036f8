// graspmap_bench_plot: the scaling curves of docs/performance.md as a PNG,
// from one or more `graspmap bench --json-out` files. Three panels against
// the leaf size (W/8, W/16, W/32): candidates per CPU second on one thread
// (fast path solid, reference dashed, log scale), the fast path's speed-up
// over the reference (log scale), and its two-thread scaling (ideal 2): on
// the wall clock (solid) and per CPU second (dashed, what free cores give).
//
//   graspmap_bench_plot OUT.png [--target SOURCE] RUN.json...
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "graspmap/core/text.hpp"
#include "graspmap/io/png_canvas.hpp"

using graspmap::io::Canvas;
using graspmap::io::Rgb;
using nlohmann::json;

namespace {

struct Point {
  double fast = 0, ref = 0, speedup = 0, scaling = 0, scaling_cpu = 0;
};
using Series = std::map<int, Point>;  // leaf div -> values

struct Panel {
  int x0, y0, x1, y1;  // plot area in pixels
  double lo, hi;       // y range (log10 when log)
  bool log;
  std::vector<int> divs;
  double px(int div) const {
    auto it = std::find(divs.begin(), divs.end(), div);
    const double q = double(it - divs.begin());
    return x0 + (x1 - x0) * (divs.size() > 1 ? q / double(divs.size() - 1) : 0.5);
  }
  double py(double v) const {
    const double t = log ? std::log10(std::max(v, 1e-30)) : v;
    return y1 - (y1 - y0) * (t - lo) / (hi - lo);
  }
};

const Rgb kColours[] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44}, {148, 103, 189}, {255, 127, 14}, {23, 190, 207}};
const Rgb kInk{30, 30, 30}, kGrid{220, 220, 220};

void frame(Canvas& c, const Panel& p, const std::string& title, const std::string& ylabel) {
  // Horizontal grid lines and labels.
  if (p.log) {
    for (int e = int(std::floor(p.lo)); e <= int(std::ceil(p.hi)); ++e) {
      const double v = std::pow(10.0, e);
      const double y = p.py(v);
      if (y < p.y0 - 1 || y > p.y1 + 1) continue;
      c.line(p.x0, y, p.x1, y, kGrid);
      const std::string s = graspmap::si_text(v, false);
      c.text(p.x0 - 8 - c.text_width(s), int(y) - 7, s, kInk);
    }
  } else {
    for (double v = std::ceil(p.lo * 4) / 4; v <= p.hi + 1e-9; v += 0.25) {
      const double y = p.py(v);
      c.line(p.x0, y, p.x1, y, kGrid);
      char b[16];
      std::snprintf(b, sizeof b, "%.2f", v);
      c.text(p.x0 - 8 - c.text_width(b), int(y) - 7, b, kInk);
    }
  }
  for (int d : p.divs) {
    const std::string s = "W/" + std::to_string(d);
    c.text(int(p.px(d)) - c.text_width(s) / 2, p.y1 + 10, s, kInk);
  }
  c.line(p.x0, p.y0, p.x0, p.y1, kInk, 2);
  c.line(p.x0, p.y1, p.x1, p.y1, kInk, 2);
  c.text(p.x0, p.y0 - 44, title, kInk, 2);
  c.text(p.x0, p.y0 - 22, ylabel, {90, 90, 90}, 2);
  c.text((p.x0 + p.x1) / 2 - c.text_width("LEAF SIZE") / 2, p.y1 + 32, "leaf size", kInk);
}

void curve(Canvas& c, const Panel& p, const Series& s, double Point::*field, Rgb col, int dash) {
  double lx = 0, ly = 0;
  bool first = true;
  for (const auto& [div, pt] : s) {
    const double v = pt.*field;
    if (!(v > 0)) continue;
    const double x = p.px(div), y = p.py(v);
    if (!first) c.line(lx, ly, x, y, col, 3, dash);
    c.rect(int(x) - 4, int(y) - 4, int(x) + 4, int(y) + 4, col);
    lx = x;
    ly = y;
    first = false;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s OUT.png [--target SOURCE] RUN.json...\n", argv[0]);
    return 2;
  }
  const std::string out = argv[1];
  std::string target;
  std::vector<json> runs;
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--target" && i + 1 < argc) {
      target = argv[++i];
      continue;
    }
    std::ifstream f(a);
    if (!f) {
      std::fprintf(stderr, "bench_plot: cannot read %s\n", a.c_str());
      return 1;
    }
    json d = json::parse(f);
    for (const json& r : d["runs"])
      if (!r.contains("skipped")) runs.push_back(r);
  }
  // The target with the most leaf sizes, unless one was named.
  if (target.empty()) {
    std::map<std::string, std::set<int>> leaves;
    for (const json& r : runs) leaves[r["target"]].insert(r["leaf_div"].get<int>());
    size_t best = 0;
    for (const auto& [t, s] : leaves)
      if (s.size() > best) best = s.size(), target = t;
  }
  std::map<std::string, Series> series;  // "gripper / metric"
  std::set<int> divs;
  for (const json& r : runs) {
    if (r["target"] != target) continue;
    const int div = r["leaf_div"];
    divs.insert(div);
    for (const json& m : r["metrics"]) {
      Point p;
      p.ref = m["reference"]["candidates_per_cpu_s"];
      p.speedup = m["speedup_cpu"];
      for (const json& f : m["fast"]) {
        if (f["threads"] == 1) p.fast = f["candidates_per_cpu_s"];
        if (f["threads"] == 2) {
          p.scaling = f.value("scaling_best", 0.0);
          p.scaling_cpu = f.value("scaling_cpu", 0.0);
        }
      }
      series[r["gripper"].get<std::string>() + " M" + std::to_string(m["metric_id"].get<int>())][div] = p;
    }
  }
  if (series.empty()) {
    std::fprintf(stderr, "bench_plot: no runs of target %s\n", target.c_str());
    return 1;
  }
  std::vector<int> dv(divs.begin(), divs.end());
  double rmin = 1e30, rmax = 0, smin = 1e30, smax = 0;
  for (const auto& [name, s] : series)
    for (const auto& [d, p] : s) {
      for (double v : {p.fast, p.ref})
        if (v > 0) rmin = std::min(rmin, v), rmax = std::max(rmax, v);
      if (p.speedup > 0) smin = std::min(smin, p.speedup), smax = std::max(smax, p.speedup);
    }
  const int W = 1650, H = 640;
  Canvas c(W, H);
  c.text(40, 16, "graspmap bench: " + target + " (one thread, per CPU second, rolls 4)", kInk, 2);
  Panel a{130, 120, 560, 520, std::floor(std::log10(rmin)), std::ceil(std::log10(rmax)), true, dv};
  Panel b{680, 120, 1060, 520, std::floor(std::log10(smin)), std::ceil(std::log10(smax)), true, dv};
  double klo = 0.75, khi = 2.25;  // the scaling panel holds every ratio measured
  for (const auto& [name, ser] : series)
    for (const auto& [d, p] : ser)
      for (double v : {p.scaling, p.scaling_cpu})
        if (v > 0) {
          klo = std::min(klo, std::floor(v * 4) / 4);
          khi = std::max(khi, std::ceil(v * 4) / 4);
        }
  Panel s{1180, 120, 1560, 520, klo, khi, false, dv};
  frame(c, a, "candidates/s, one thread", "fast solid, reference dashed");
  frame(c, b, "speed-up fast / reference", "same candidates, one thread");
  frame(c, s, "two-thread scaling (ideal 2)", "wall solid, per CPU second dashed");
  s.divs = dv;
  c.line(s.x0, s.py(2.0), s.x1, s.py(2.0), {120, 120, 120}, 2, 8);
  int q = 0, ly = 575;
  for (const auto& [name, ser] : series) {
    const Rgb col = kColours[q % 6];
    curve(c, a, ser, &Point::fast, col, 0);
    curve(c, a, ser, &Point::ref, col, 10);
    curve(c, b, ser, &Point::speedup, col, 0);
    curve(c, s, ser, &Point::scaling, col, 0);
    curve(c, s, ser, &Point::scaling_cpu, col, 10);
    const int lx = 130 + q * 360;
    c.rect(lx, ly + 4, lx + 30, ly + 9, col);
    c.text(lx + 40, ly, name, kInk, 2);
    ++q;
  }
  if (!c.write_png(out)) {
    std::fprintf(stderr, "bench_plot: cannot write %s\n", out.c_str());
    return 1;
  }
  std::printf("bench_plot: wrote %s (%s, %zu series)\n", out.c_str(), target.c_str(), series.size());
  return 0;
}
