#include "graspmap/plan/request_checks.hpp"

#include "graspmap/core/text.hpp"

namespace graspmap {

namespace {

void check_whole(const WholeRange& r, int64_t v) {
  if (!in_range(r, v)) throw InvalidRequest(whole_refusal(r, std::to_string(v)));
}

void check_real(const RealRange& r, double v) {
  if (!in_range(r, v)) throw InvalidRequest(real_refusal(r, number_text(v)));
}

}  // namespace

bool in_range(const WholeRange& r, int64_t v) { return v >= r.lo && v <= r.hi; }

bool in_range(const RealRange& r, double v) {
  return std::isfinite(v) && (r.sign == NumberSign::Any || (r.sign == NumberSign::Positive ? v > 0 : v >= 0));
}

std::string whole_refusal(const WholeRange& r, const std::string& value) {
  return std::string(r.option) + " " + value + " is out of range: give a whole number from " + std::to_string(r.lo) +
         " to " + std::to_string(r.hi);
}

std::string real_refusal(const RealRange& r, const std::string& value) {
  const char* need = r.sign == NumberSign::Positive      ? "a finite number > 0"
                     : r.sign == NumberSign::NonNegative ? "a finite number >= 0"
                                                         : "a finite number";
  return std::string(r.option) + " " + value + " is out of range: give " + need +
         (*r.unit ? std::string(" (") + r.unit + ")" : std::string());
}

std::string choice_list(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i == 0 ? "" : (i + 1 == v.size() ? " or " : ", ")) + v[i];
  return s;
}

std::string choice_refusal(const std::string& option, const std::string& value, const std::vector<std::string>& choices) {
  return option + " '" + value + "' is not one of " + choice_list(choices);
}

const std::vector<std::string>& layout_choices() {
  static const std::vector<std::string> names{"auto", "dense", "sparse"};
  return names;
}

const std::vector<std::string>& backend_choices() {
  static const std::vector<std::string> names{"cpu", "reference", "cuda", "mpi"};
  return names;
}

void check_request_numbers(const RequestNumbers& n) {
  namespace L = request_limits;
  if (n.at)
    for (double x : {n.at->x, n.at->y, n.at->z})
      if (!std::isfinite(x))
        throw InvalidRequest("local: --at " + number_text(n.at->x) + " " + number_text(n.at->y) + " " +
                             number_text(n.at->z) + " is not a finite point; give X Y Z in metres, on or near the target");
  if (!std::isnan(n.leaf)) check_real(L::leaf, n.leaf);
  check_whole(L::rolls, n.rolls);
  check_real(L::standoff, n.standoff);
  check_whole(L::top, n.top);
  check_whole(L::threads, n.threads);
  if (!std::isnan(n.nms_radius)) check_real(L::nms_radius, n.nms_radius);
  check_whole(L::normal_radius, n.normal_radius);
  if (n.mass) check_real(L::mass, *n.mass);
  check_real(L::density, n.density);
  if (!n.roi.empty()) {
    if (n.roi.size() != 6) throw InvalidRequest("--roi takes six numbers: XMIN YMIN ZMIN XMAX YMAX ZMAX");
    for (double v : n.roi)
      if (!std::isfinite(v)) throw InvalidRequest("--roi values must be finite");
    if (n.roi[0] > n.roi[3] || n.roi[1] > n.roi[4] || n.roi[2] > n.roi[5])
      throw InvalidRequest("--roi XMIN YMIN ZMIN XMAX YMAX ZMAX needs each min <= max");
  }
}

GridLayout layout_named(const std::string& name) {
  const std::optional<GridLayout> layout = layout_from_name(name);
  if (!layout) throw InvalidRequest(choice_refusal("--layout", name, layout_choices()));
  return *layout;
}

PlanBackend backend_named(const std::string& name) {
  const std::optional<PlanBackend> backend = plan_backend_from_name(name);
  if (!backend) throw InvalidRequest(choice_refusal("--backend", name, backend_choices()));
  return *backend;
}

}  // namespace graspmap
