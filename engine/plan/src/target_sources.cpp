#include "graspmap/plan/target_sources.hpp"

#include <algorithm>
#include <stdexcept>

#include "graspmap/io/sha256.hpp"
#include "graspmap/core/text.hpp"
#include "graspmap/plan/plan_refused.hpp"
#include "graspmap/target.hpp"

namespace graspmap {

namespace {

std::vector<std::pair<std::string, std::string>> reader_options(const TargetSources& t, double leaf) {
  std::vector<std::pair<std::string, std::string>> r;
  if (!std::isnan(leaf)) r.push_back({"leaf", exact_text(leaf)});
  if (t.voxels > 0) r.push_back({"voxels", std::to_string(t.voxels)});
  if (!t.units.empty()) r.push_back({"units", t.units});
  if (!std::isnan(t.scale)) r.push_back({"scale", exact_text(t.scale)});
  if (!t.transform.empty()) r.push_back({"transform", t.transform});
  for (const std::string& kv : t.options) {
    size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw PlanRefused(PlanRefused::Reason::ReaderOptionNotKeyValue, kv);
    r.push_back({kv.substr(0, eq), kv.substr(eq + 1)});
  }
  return r;
}

std::string source_sha256(const std::vector<std::string>& sources) {
  auto hash_of = [](const std::string& t) {
    return t.rfind("builtin:", 0) == 0 ? io::string_sha256(t) : io::file_sha256(t);
  };
  if (sources.size() == 1) return hash_of(sources[0]);
  std::string all;
  for (const std::string& t : sources) all += hash_of(t) + "\n";
  return io::string_sha256(all);
}

// One read per source, merged into the first's set.
void read_and_merge(const PluginRegistry& reg, const TargetSources& t,
                    const std::vector<std::pair<std::string, std::string>>& opts, LoadedTargets& out) {
  const std::vector<std::string>& sources = t.sources;
  for (size_t v = 0; v < sources.size(); ++v) {
    TargetRequest req{sources[v], t.reader, opts};
    std::string reader;
    VoxelSet s = read_target(reg, req, &reader);
    if (v == 0) {
      out.set = std::move(s);
      out.reader = reader;
      continue;
    }
    if (s.leaf != out.set.leaf)
      throw std::runtime_error("targets '" + sources[0] + "' and '" + sources[v] + "' have different leaf sizes (" +
                               exact_text(out.set.leaf) + " and " + exact_text(s.leaf) +
                               " m); they cannot be merged");
    if (reader != out.reader) out.reader += "+" + reader;
    out.set.merge_voxels(s);
    for (auto& kv : s.info) out.set.info[kv.first + "[" + std::to_string(v) + "]"] = kv.second;
  }
  if (sources.size() > 1) out.set.info["views"] = std::to_string(sources.size()) + " merged (shared frame)";
}

// A hash of the voxels themselves (leaf and boxes, in order): what stands for
// the input file's hash when the voxels came in memory.
std::string voxels_sha256(const VoxelSet& set) {
  std::string bytes = exact_text(set.leaf) + "\n";
  for (const VoxelBox& b : set.boxes)
    bytes += std::to_string(b.min.i) + " " + std::to_string(b.min.j) + " " + std::to_string(b.min.k) + " " +
             std::to_string(b.size[0]) + " " + std::to_string(b.size[1]) + " " + std::to_string(b.size[2]) + "\n";
  return io::string_sha256(bytes);
}

}  // namespace

bool reader_voxelises(const std::string& name) { return name == "mesh" || name == "cloud"; }

double default_leaf(const Gripper& g, std::string* why) {
  double w = g.width / 8, d = g.depth / 2, t = g.thickness / 2;
  double h = std::min(w, std::min(d, t));
  if (why) {
    const char* term = h == w ? "W/8" : (h == d ? "D/2" : "T/2");
    *why = "default leaf " + exact_text(h) + " m = min(W/8, D/2, T/2) = " + term + " of gripper '" + g.name +
           "' (W " + number_text(g.width) + ", D " + number_text(g.depth) + ", T " + number_text(g.thickness) +
           " m): fine enough that the jaw region spans >= 8 voxels across and >= 2 along depth and thickness, "
           "so the map does not alias";
  }
  return h;
}

LoadedTargets load_targets(const PluginRegistry& reg, const TargetSources& t, const Gripper* region,
                           const std::function<void(const std::string& why)>& chose_leaf) {
  using R = PlanRefused::Reason;
  const std::vector<std::string>& sources = t.sources;
  if (t.given_voxels) {
    LoadedTargets given;
    given.set = *t.given_voxels;
    given.reader = "memory";
    given.source = t.source_name;
    given.sha256 = voxels_sha256(given.set);
    return given;
  }
  if (!std::isnan(t.leaf) && t.voxels > 0) throw PlanRefused(R::LeafAndVoxelCount);
  if (!std::isnan(t.scale) && !(t.scale > 0 && std::isfinite(t.scale))) throw PlanRefused(R::ScaleNotPositive);
  LoadedTargets out;
  const LoadedPlugin& first = reg.reader_for(sources.at(0), t.reader);
  double leaf = t.leaf;
  if (std::isnan(leaf) && t.voxels == 0 && reader_voxelises(first.name)) {
    if (!region) throw PlanRefused(R::ReaderNeedsLeaf, first.name);
    std::string why;
    leaf = default_leaf(*region, &why);
    if (chose_leaf) chose_leaf(why);
  }
  if (t.voxels > 0 && sources.size() > 1) throw PlanRefused(R::VoxelCountOfSeveralSources);
  auto opts = reader_options(t, leaf);
  for (const std::string& s : sources) out.source += (out.source.empty() ? "" : ";") + s;

  if (t.register_views) {
    if (sources.size() < 2) throw PlanRefused(R::RegistrationNeedsTwoSources);
    if (std::string(first.name) != "cloud") throw PlanRefused(R::RegistrationNeedsClouds, first.name);
    opts.push_back({"register", "icp"});
    TargetRequest req{out.source, t.reader.empty() ? std::string("cloud") : t.reader, opts};
    out.set = read_target(reg, req, &out.reader);
  } else {
    read_and_merge(reg, t, opts, out);
  }
  out.sha256 = source_sha256(sources);
  if (!t.source_name.empty()) out.source = t.source_name;
  return out;
}

}  // namespace graspmap
