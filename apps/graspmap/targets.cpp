#include "targets.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "graspmap/grid.hpp"
#include "graspmap/io/sha256.hpp"
#include "graspmap/target.hpp"
#include "cli_values.hpp"
#include "job.hpp"

namespace graspmap::app {

void add_reader_flags(CLI::App* c, RunOptions& o) {
  c->add_option("--voxels", o.voxels, "voxels along the longest side, instead of --leaf (mesh and cloud readers)")
      ->transform(whole_number("--voxels", 1, UINT32_MAX));
  c->add_option("--units", o.units, "units of the input file: m, cm, mm, um, km, in, ft (mesh and cloud readers)");
  c->add_option("--scale", o.scale, "scale factor applied after --units (mesh and cloud readers)")
      ->transform(real_number("--scale", Sign::Positive));
  c->add_option("--transform", o.transform,
                "affine map applied after units and scale: 3 numbers (translation) or 12/16 (row-major 3x4/4x4)");
  c->add_flag("--register", o.register_views, "align several cloud targets (--target, or voxelize inputs) to the first by ICP");
  c->add_option("--reader-option", o.reader_options,
                "extra reader option KEY=VALUE (repeatable), e.g. roi=X0,Y0,Z0,X1,Y1,Z1 sor_k=30 range=0,2");
}

void add_layout_flags(CLI::App* c, std::string& layout, uint64_t& max_memory) {
  c->add_option("--layout", layout,
                "grid layout: dense (bit-packed box), sparse (only the 64x8x8 bricks holding voxels) or auto "
                "(dense when it fits --max-memory, else sparse); the maps are identical")
      ->transform(one_of("--layout", {"auto", "dense", "sparse"}))
      ->capture_default_str();
  c->add_option_function<std::string>(
       "--max-memory", [&max_memory](const std::string& v) { max_memory = parse_bytes(v); },
       "memory budget in bytes, K/M/G/T suffixes (512M, 4G); default: the memory available now")
      ->transform(byte_size("--max-memory"));
}

bool reader_voxelises(const std::string& name) { return name == "mesh" || name == "cloud"; }

double default_leaf(const Gripper& g, std::string* why) {
  double w = g.width / 8, d = g.depth / 2, t = g.thickness / 2;
  double h = std::min(w, std::min(d, t));
  if (why) {
    const char* term = h == w ? "W/8" : (h == d ? "D/2" : "T/2");
    *why = "default leaf " + exact(h) + " m = min(W/8, D/2, T/2) = " + term + " of gripper '" + g.name + "' (W " +
           fmt(g.width) + ", D " + fmt(g.depth) + ", T " + fmt(g.thickness) +
           " m): fine enough that the jaw region spans >= 8 voxels across and >= 2 along depth and thickness, "
           "so the map does not alias; give --leaf or --voxels to choose";
  }
  return h;
}

namespace {

std::vector<std::pair<std::string, std::string>> reader_options(const RunOptions& o, double leaf) {
  std::vector<std::pair<std::string, std::string>> r;
  if (!std::isnan(leaf)) r.push_back({"leaf", exact(leaf)});
  if (o.voxels > 0) r.push_back({"voxels", std::to_string(o.voxels)});
  if (!o.units.empty()) r.push_back({"units", o.units});
  if (!std::isnan(o.scale)) r.push_back({"scale", exact(o.scale)});
  if (!o.transform.empty()) r.push_back({"transform", o.transform});
  for (const std::string& kv : o.reader_options) {
    size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::runtime_error("--reader-option '" + kv + "' must be KEY=VALUE");
    r.push_back({kv.substr(0, eq), kv.substr(eq + 1)});
  }
  return r;
}

}  // namespace

LoadedTargets load_targets(const PluginRegistry& reg, const RunOptions& o, const Gripper* gripper) {
  std::vector<std::string> targets = o.targets;
  if (targets.empty()) targets.push_back(o.target);
  if (!std::isnan(o.leaf) && o.voxels > 0) throw std::runtime_error("give --leaf or --voxels, not both");
  if (!std::isnan(o.scale) && !(o.scale > 0 && std::isfinite(o.scale)))
    throw std::runtime_error("--scale must be a finite number > 0");
  LoadedTargets out;
  const LoadedPlugin& first = reg.reader_for(targets[0], o.reader);
  double leaf = o.leaf;
  if (std::isnan(leaf) && o.voxels == 0 && reader_voxelises(first.name)) {
    if (!gripper)
      throw std::runtime_error("reader '" + std::string(first.name) + "' needs a leaf size: give --leaf H or --voxels N");
    std::string why;
    leaf = default_leaf(*gripper, &why);
    if (!o.quiet) std::printf("leaf     %s\n", why.c_str());
  }
  if (o.voxels > 0 && targets.size() > 1)
    throw std::runtime_error("--voxels with several targets would give each its own leaf; use --leaf");
  auto opts = reader_options(o, leaf);
  std::string joined;
  for (const std::string& t : targets) joined += (joined.empty() ? "" : ";") + t;
  out.source = joined;

  if (o.register_views) {
    if (targets.size() < 2) throw std::runtime_error("--register needs at least two --target views");
    if (std::string(first.name) != "cloud")
      throw std::runtime_error("--register aligns point clouds: the targets must be read by the cloud reader, not '" +
                               std::string(first.name) + "'");
    opts.push_back({"register", "icp"});
    TargetRequest req{joined, o.reader.empty() ? std::string("cloud") : o.reader, opts};
    out.set = read_target(reg, req, &out.reader);
  } else {
    for (size_t v = 0; v < targets.size(); ++v) {
      TargetRequest req{targets[v], o.reader, opts};
      std::string reader;
      VoxelSet s = read_target(reg, req, &reader);
      if (v == 0) {
        out.set = std::move(s);
        out.reader = reader;
        continue;
      }
      if (s.leaf != out.set.leaf)
        throw std::runtime_error("targets '" + targets[0] + "' and '" + targets[v] + "' have different leaf sizes (" +
                                 exact(out.set.leaf) + " and " + exact(s.leaf) + " m); they cannot be merged");
      if (reader != out.reader) out.reader += "+" + reader;
      out.set.merge_voxels(s);
      for (auto& kv : s.info) out.set.info[kv.first + "[" + std::to_string(v) + "]"] = kv.second;
    }
    if (targets.size() > 1) out.set.info["views"] = std::to_string(targets.size()) + " merged (shared frame)";
  }
  auto hash_of = [](const std::string& t) {
    return t.rfind("builtin:", 0) == 0 ? io::string_sha256(t) : io::file_sha256(t);
  };
  if (targets.size() == 1) {
    out.sha256 = hash_of(targets[0]);
  } else {
    std::string all;
    for (const std::string& t : targets) all += hash_of(t) + "\n";
    out.sha256 = io::string_sha256(all);
  }
  return out;
}

}  // namespace graspmap::app
