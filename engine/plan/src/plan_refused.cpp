#include "graspmap/plan/plan_refused.hpp"

#include "graspmap/core/text.hpp"

namespace graspmap {

namespace {

// In the order of PlanRefused::Reason.
const char* const kReasonText[] = {
    "a leaf size and a voxel count were both given; give one",
    "the scale must be a finite number > 0",
    "the reader voxelises and needs a leaf size or a voxel count",
    "a voxel count with several sources would give each its own leaf",
    "a reader option must be KEY=VALUE",
    "registration needs at least two views",
    "registration aligns point clouds, which the first source's reader does not read",
    "the target has no surface voxel",
    "no surface voxel lies inside the region of interest",
    "the approach cone and the reach sphere leave no candidate",
};

std::string reason_text(PlanRefused::Reason r, const std::string& subject) {
  return kReasonText[size_t(r)] + (subject.empty() ? "" : " ('" + subject + "')");
}

std::string point_text(const Vec3& p, std::string (*text)(double)) {
  return "(" + text(p.x) + ", " + text(p.y) + ", " + text(p.z) + ")";
}

std::string six_digits(double v) { return number_text(v); }

}  // namespace

PlanRefused::PlanRefused(Reason reason, std::string subject)
    : std::runtime_error(reason_text(reason, subject)), reason_(reason), subject_(std::move(subject)) {}

PointOutsideGrid::PointOutsideGrid(const Vec3& l, const Vec3& h)
    : std::runtime_error("the point lies outside the target's grid " + point_text(l, six_digits) + " .. " +
                         point_text(h, six_digits) + " m"),
      lo(l),
      hi(h) {}

PointNotOnSurface::PointNotOnSurface(const Vec3& n)
    : std::runtime_error("the point is not in a surface voxel; the nearest surface voxel's centre is " +
                         point_text(n, exact_text)),
      nearest(n) {}

}  // namespace graspmap
