#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

#include "graspmap/plan/simulate.hpp"
#include "graspmap/sim/stratified_sample.hpp"

namespace graspmap {

namespace trial_candidates_internal {

// A voxel and roll of a file, as written there.
struct Listed {
  Index3 voxel;
  int64_t roll = 0;
};

std::vector<TrialCandidate> best_of_each_metric(const PlanResult& plan) {
  std::vector<TrialCandidate> out;
  std::set<std::pair<uint32_t, uint32_t>> seen;
  for (const MetricResult& m : plan.metrics)
    for (const RankedGrasp& g : m.grasps)
      if (seen.insert({g.surface_index, g.roll}).second) out.push_back({g.surface_index, g.roll});
  return out;
}

std::vector<TrialCandidate> sampled(const PlanResult& plan, uint64_t n, uint64_t seed) {
  const MapValues& map = plan.metrics.at(0).map;
  std::vector<TrialCandidate> out;
  for (size_t i : sim::stratified_sample(map.value, size_t(n), seed))
    out.push_back({plan.sweep.voxels[i], map.best_roll[i]});
  return out;
}

std::vector<Listed> read_grasps_json(const std::string& path, std::istream& in) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception&) {
    throw std::runtime_error("--candidates " + path + " is not valid JSON (a grasps.json or a CSV of i,j,k,roll)");
  }
  if (!j.is_object() || !j.contains("grasps") || !j["grasps"].is_array())
    throw std::runtime_error("--candidates " + path + " has no \"grasps\" list (a grasps.json or a CSV of i,j,k,roll)");
  std::vector<Listed> out;
  for (const auto& g : j["grasps"]) {
    const auto& v = g.contains("voxel") ? g["voxel"] : nlohmann::json();
    const auto& r = g.contains("roll_index") ? g["roll_index"] : nlohmann::json();
    if (!v.is_array() || v.size() != 3 || !v[0].is_number_integer() || !v[1].is_number_integer() ||
        !v[2].is_number_integer() || !r.is_number_integer())
      throw std::runtime_error("--candidates " + path + ": grasp " + std::to_string(out.size() + 1) +
                               " has no integer \"voxel\" [i, j, k] and \"roll_index\"");
    out.push_back({{v[0].get<int32_t>(), v[1].get<int32_t>(), v[2].get<int32_t>()}, r.get<int64_t>()});
  }
  return out;
}

// Rows "i,j,k,roll"; a first row that does not start with a number is a header.
std::vector<Listed> read_csv(const std::string& path, std::istream& in) {
  std::vector<Listed> out;
  std::string line;
  for (size_t row = 1; std::getline(in, line); ++row) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const size_t first = line.find_first_not_of(" \t");
    if (row == 1 && !(std::isdigit(static_cast<unsigned char>(line[first])) || line[first] == '-')) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    long long i, j, k, roll;
    std::string rest;
    if (!(fields >> i >> j >> k >> roll) || (fields >> rest) || i < INT32_MIN || i > INT32_MAX || j < INT32_MIN ||
        j > INT32_MAX || k < INT32_MIN || k > INT32_MAX)
      throw std::runtime_error("--candidates " + path + ": row " + std::to_string(row) +
                               " is not i,j,k,roll (four integers)");
    out.push_back({{int32_t(i), int32_t(j), int32_t(k)}, roll});
  }
  return out;
}

std::vector<TrialCandidate> from_file(const PlanResult& plan, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("--candidates " + path + " cannot be read (best, sample:N or a file)");
  const int first = (in >> std::ws).peek();
  const std::vector<Listed> listed = first == '{' ? read_grasps_json(path, in) : read_csv(path, in);
  if (listed.empty()) throw std::runtime_error("--candidates " + path + " lists no candidate");
  const PreparedTarget& t = plan.prepared->target;
  const uint32_t rolls = plan.sweep.rolls;
  std::vector<TrialCandidate> out;
  for (const Listed& c : listed) {
    const std::string where = "(" + std::to_string(c.voxel.i) + ", " + std::to_string(c.voxel.j) + ", " +
                              std::to_string(c.voxel.k) + ")";
    const int64_t s = t.surface.find(t.grid, c.voxel.i, c.voxel.j, c.voxel.k);
    const auto& scored = plan.sweep.voxels;
    if (s < 0 || !std::binary_search(scored.begin(), scored.end(), uint32_t(s)))
      throw std::runtime_error("--candidates " + path + ": voxel " + where + " is not a surface voxel of the target");
    if (c.roll < 0 || c.roll >= int64_t(rolls))
      throw std::runtime_error("--candidates " + path + ": voxel " + where + " has roll " + std::to_string(c.roll) +
                               ", outside 0.." + std::to_string(rolls - 1) + " (--rolls " + std::to_string(rolls) +
                               ")");
    out.push_back({uint32_t(s), uint32_t(c.roll)});
  }
  return out;
}

// N of "sample:N", a whole number >= 1.
uint64_t sample_count(const std::string& spelling) {
  const std::string n = spelling.substr(7);
  if (n.empty() || n.size() > 9 || n.find_first_not_of("0123456789") != std::string::npos || std::stoull(n) == 0)
    throw std::runtime_error("--candidates " + spelling + ": N must be a whole number from 1 to 999999999");
  return std::stoull(n);
}

}  // namespace trial_candidates_internal

std::vector<TrialCandidate> choose_trial_candidates(const PlanResult& plan, const SimulateRequest& request) {
  using namespace trial_candidates_internal;
  const std::string& c = request.candidates;
  if (c == "best") return best_of_each_metric(plan);
  if (c.rfind("sample:", 0) == 0) return sampled(plan, sample_count(c), request.seed);
  return from_file(plan, c);
}

}  // namespace graspmap
