// `graspmap route --from RUN_DIR --start X Y Z --goal X Y Z --out DIR`: reads
// a plan's map.ply, finds the re-grasp route through the plan layer
// (graspmap/plan/route.hpp), writes route.json and, through the png and html
// exporters, route.png and route.html; without a route it names the gap and writes nothing.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "graspmap/core/text.hpp"
#include "graspmap/io/atomic_file.hpp"
#include "graspmap/io/map_ply.hpp"
#include "graspmap/plan/route.hpp"
#include "graspmap/plugin_host.hpp"
#include "graspmap/pose.hpp"
#include "cli_values.hpp"
#include "graspmap/plan/exporters.hpp"
#include "options.hpp"

namespace graspmap::app {

namespace {

struct RouteOptions {
  std::string from;
  std::vector<double> start, goal;
  double step_max = NAN;  // default: 4 x the map's nms radius
  double step_min = 0, score_min = 0;
  std::string out = "graspmap-route";
  std::vector<std::string> plugin_dirs;
  bool quiet = false;
};

RouteOptions g_route;

using ojson = nlohmann::ordered_json;

ojson vec_json(const Vec3& v) { return ojson::array({v.x, v.y, v.z}); }

std::string point_text(const Vec3& p) {
  return "(" + number_text(p.x) + ", " + number_text(p.y) + ", " + number_text(p.z) + ")";
}

// The map's header comments as a table, and one of them as a number.
struct MapComments {
  std::map<std::string, std::string> kv;
  std::string path;
  std::string text(const std::string& key) const {
    const auto it = kv.find(key);
    return it == kv.end() ? "" : it->second;
  }
  double number(const std::string& key) const {
    const std::string t = text(key);
    char* e = nullptr;
    const double v = std::strtod(t.c_str(), &e);
    if (t.empty() || *e || !std::isfinite(v))
      throw std::runtime_error("'" + path + "' has no number in its '" + key + "' comment; give the map.ply of a plan");
    return v;
  }
};

RouteMap route_map(const io::MapPlyData& ply, const MapComments& c) {
  RouteMap m;
  m.leaf = ply.leaf;
  m.rolls = ply.rolls;
  // A map made with --depths keeps each roll's best over several standoffs but
  // not which standoff each roll's score was posed at, so its poses cannot be rebuilt.
  if (!c.text("depths").empty())
    throw std::runtime_error("'" + c.path + "' was planned with --depths " + c.text("depths") +
                             ": a route needs the map of a plan at one standoff; plan again with --standoff");
  m.standoff = c.number("standoff");
  m.nms_radius = c.number("nms_radius");
  m.voxels = ply.voxels;
  m.normals = ply.normals;
  m.roll_scores = ply.roll_scores;
  return m;
}

std::string route_json(const RouteOptions& o, const std::string& map_path, const MapComments& c,
                       const RouteResult& r, const RouteRequest& q, uint32_t rolls) {
  ojson j;
  j["format_version"] = 1;
  j["from"] = map_path;
  j["source"] = c.text("source");
  j["metric"] = c.text("metric");
  j["gripper"] = c.text("gripper");
  j["start"] = vec_json(q.start);
  j["goal"] = vec_json(q.goal);
  j["step_max"] = q.step_max;
  j["step_min"] = q.step_min;
  j["score_min"] = o.score_min;
  j["nms_radius"] = c.number("nms_radius");
  j["grasps_considered"] = r.nodes.size();
  j["steps"] = r.route.size() - 1;
  j["weakest_score"] = r.weakest_score;
  ojson grasps = ojson::array(), lengths = ojson::array();
  double total = 0;
  for (size_t s = 0; s < r.route.size(); ++s) {
    const Grasp& g = r.nodes[r.route[s]];
    grasps.push_back({{"step", s},
                      {"score", g.score},
                      {"position", vec_json(g.frame.o)},
                      {"approach", vec_json(g.frame.y)},
                      {"closing", vec_json(g.frame.x)},
                      {"binormal", vec_json(g.frame.z)},
                      {"quaternion_wxyz", frame_quaternion(g.frame)},
                      {"roll_index", g.roll},
                      {"roll_deg", roll_degrees(g.roll, rolls)}});
    if (s > 0) {
      const double d = norm(g.frame.o - r.nodes[r.route[s - 1]].frame.o);
      lengths.push_back(d);
      total += d;
    }
  }
  j["length"] = total;
  j["step_lengths"] = lengths;
  j["grasps"] = grasps;
  return j.dump(2) + "\n";
}

// The route's grasps as a run's best grasps, over the map: what the png
// exporter draws (route.png) and the html exporter shows (route.html).
void route_picture(const RouteOptions& o, const io::MapPlyData& ply, const MapComments& c, const RouteResult& r,
                   PendingOutputs& pending) {
  PluginRegistry reg;
  reg.discover(o.plugin_dirs);
  std::vector<const LoadedPlugin*> views;
  for (const char* format : {"png", "html"}) {
    size_t found = 0;
    for (const LoadedPlugin* p : reg.exporters())
      if (std::strcmp(p->exporter()->format, format) == 0) views.push_back(p), ++found;
    if (!found && !o.quiet)
      std::fprintf(stderr, "graspmap: note: no %s exporter found; route.%s is not written\n", format, format);
  }
  if (views.empty()) return;
  io::GraspsDocument doc;
  doc.source = c.text("source");
  doc.leaf = ply.leaf;
  doc.rolls = ply.rolls;
  doc.gripper.name = c.text("gripper");
  doc.gripper.width = c.number("gripper_width");
  doc.gripper.depth = c.number("gripper_depth");
  doc.gripper.thickness = c.number("gripper_thickness");
  doc.metric = c.text("metric");
  doc.metric_id = int32_t(c.number("metric_id"));
  doc.grasps_are_route = true;
  std::vector<uint32_t> map_index;
  for (size_t s = 0; s < r.route.size(); ++s) {
    const Grasp& g = r.nodes[r.route[s]];
    io::GraspRecord x;
    x.rank = uint32_t(s + 1);
    x.score = g.score;
    x.voxel = ply.voxels[g.surface_index];
    x.frame = g.frame;
    x.quaternion_wxyz = frame_quaternion(g.frame);
    x.roll_index = g.roll;
    x.roll_deg = roll_degrees(g.roll, ply.rolls);
    doc.grasps.push_back(x);
    map_index.push_back(g.surface_index);
  }
  run_exporters(views, doc, ply, map_index, o.out, pending);
}

// Six significant digits, rounded up beyond the steps' rounding (route.hpp):
// a step_max that closes the gap.
std::string at_least(double v) {
  std::string t = number_text(v);
  if (std::strtod(t.c_str(), nullptr) * (1 + 1e-9) < v) t = number_text(v * (1 + 1e-6));
  return t;
}

std::string no_route_line(const RouteResult& r, const RouteRequest& q) {
  const std::string ends = "the grasp nearest the start " + point_text(r.nodes[r.start_node].frame.o) +
                           " and the grasp nearest the goal " + point_text(r.nodes[r.goal_node].frame.o);
  const std::string over = " over " + std::to_string(r.nodes.size()) + " good grasps";
  if (std::isinf(r.gap))
    return "no route joins " + ends + over + ", whatever --step-max: steps shorter than --step-min " +
           number_text(q.step_min) + " m are the only links; lower --step-min or --score-min";
  return "no route of steps within [" + number_text(q.step_min) + ", " + number_text(q.step_max) + "] m joins " +
         ends + over + "; the largest gap to close is " + at_least(r.gap) + " m: give --step-max " +
         at_least(r.gap) + " or more, or lower --score-min";
}

}  // namespace

CLI::App* add_route_command(CLI::App& app) {
  RouteOptions& o = g_route;
  auto* c = app.add_subcommand("route", "the fewest-step re-grasp route across a plan's map");
  c->add_option("--from", o.from, "a plan's output folder (its map.ply; several metrics: RUN_DIR/NAME)")->required();
  c->add_option("--start", o.start, "X Y Z: the route starts at the good grasp nearest this point (metres)")
      ->expected(3)
      ->required();
  c->add_option("--goal", o.goal, "X Y Z: the route ends at the good grasp nearest this point (metres)")
      ->expected(3)
      ->required();
  c->add_option("--step-max", o.step_max, "longest step between grasp origins in metres (default 4 x nms radius)")
      ->transform(real_number("--step-max", Sign::Positive, "metres"));
  c->add_option("--step-min", o.step_min, "shortest step in metres")
      ->transform(real_number("--step-min", Sign::NonNegative, "metres"))
      ->capture_default_str();
  c->add_option("--score-min", o.score_min, "only grasps scoring at least this (and above 0)")
      ->transform(real_number("--score-min", Sign::NonNegative))
      ->capture_default_str();
  c->add_option("--out", o.out, "output folder")->capture_default_str();
  c->add_option("--plugin-dir", o.plugin_dirs, "extra plugin folder, searched first (repeatable)");
  c->add_flag("--quiet", o.quiet, "no summary");
  return c;
}

int run_route() {
  const RouteOptions& o = g_route;
  for (const std::vector<double>* p : {&o.start, &o.goal})
    for (double x : *p)
      if (!std::isfinite(x)) throw std::runtime_error("--start and --goal must be finite points X Y Z in metres");
  const std::string map_path = o.from + "/map.ply";
  const io::MapPlyData ply = io::read_map_ply(map_path);
  MapComments c;
  c.path = map_path;
  for (const auto& kv : ply.comments) c.kv[kv.first] = kv.second;
  const RouteMap m = route_map(ply, c);
  RouteRequest q;
  q.start = {o.start[0], o.start[1], o.start[2]};
  q.goal = {o.goal[0], o.goal[1], o.goal[2]};
  q.step_max = std::isnan(o.step_max) ? 4 * m.nms_radius : o.step_max;
  q.step_min = o.step_min;
  q.score_min = o.score_min;
  if (!(q.step_max > 0) || q.step_min > q.step_max)
    throw std::runtime_error("--step-min " + number_text(q.step_min) + " m exceeds --step-max " +
                             number_text(q.step_max) + " m (or the map's nms radius is 0: give --step-max)");
  const RouteResult r = plan_route(m, q);
  if (r.nodes.empty())
    throw std::runtime_error("no grasp of '" + map_path + "' scores at least --score-min " +
                             number_text(o.score_min) + " (and above 0); lower it");
  if (r.route.empty()) throw std::runtime_error(no_route_line(r, q));
  make_output_dirs(o.out);
  PendingOutputs pending;
  auto json = std::make_unique<io::AtomicFile>(o.out + "/route.json");
  json->stream() << route_json(o, map_path, c, r, q, ply.rolls);
  pending.add(std::move(json), {"json", o.out + "/route.json"});
  route_picture(o, ply, c, r, pending);
  pending.commit_all();
  if (o.quiet) return 0;
  std::printf("route    %zu steps over %zu good grasps (score >= %s, nms radius %s m), steps within [%s, %s] m\n",
              r.route.size() - 1, r.nodes.size(), number_text(o.score_min).c_str(),
              number_text(m.nms_radius).c_str(), number_text(q.step_min).c_str(), number_text(q.step_max).c_str());
  std::printf("  step  score     position (m)\n");
  for (size_t s = 0; s < r.route.size(); ++s) {
    const Grasp& g = r.nodes[r.route[s]];
    std::printf("  %4zu  %.6f  (%9.4f, %9.4f, %9.4f)\n", s, g.score, g.frame.o.x, g.frame.o.y, g.frame.o.z);
  }
  std::printf("weakest  %.6f\nwrote\n", r.weakest_score);
  for (const ExportedFile& f : pending.files()) std::printf("  %-5s %s\n", f.format.c_str(), f.path.c_str());
  return 0;
}

}  // namespace graspmap::app
