#include "graspmap/plan/error_text.hpp"

#include <new>

#include "graspmap/core/text.hpp"
#include "graspmap/grid_layout.hpp"
#include "graspmap/plan/plan_refused.hpp"
#include "graspmap/plugin_errors.hpp"
#include "graspmap/resource_guard.hpp"

namespace graspmap {

namespace {

std::string refusal_line(const PlanRefused& e) {
  using R = PlanRefused::Reason;
  const std::string& s = e.subject();
  switch (e.reason()) {
    case R::LeafAndVoxelCount: return "give --leaf or --voxels, not both";
    case R::ScaleNotPositive: return "--scale must be a finite number > 0";
    case R::ReaderNeedsLeaf: return "reader '" + s + "' needs a leaf size: give --leaf H or --voxels N";
    case R::VoxelCountOfSeveralSources: return "--voxels with several targets would give each its own leaf; use --leaf";
    case R::ReaderOptionNotKeyValue: return "--reader-option '" + s + "' must be KEY=VALUE";
    case R::RegistrationNeedsTwoSources: return "--register needs at least two --target views";
    case R::RegistrationNeedsClouds:
      return "--register aligns point clouds: the targets must be read by the cloud reader, not '" + s + "'";
    case R::NoSurfaceVoxel: return "the target has no surface voxel";
    case R::NoSurfaceVoxelInRoi: return "no surface voxel lies inside --roi; widen it (see `graspmap info`)";
    case R::NoCandidateAfterFilters:
      return "--approach-cone and --reach leave no candidate; widen the cone's angle or the reach radius";
  }
  return e.what();
}

std::string layout_line(const LayoutDoesNotFit& e) {
  switch (e.requested()) {
    case GridLayout::Dense:
      return "--layout dense: " + e.estimates() +
             "; use --layout auto or sparse, raise --max-memory, or use a coarser leaf size";
    case GridLayout::Sparse:
      return "--layout sparse: " + e.estimates() + "; raise --max-memory or use a coarser leaf size";
    case GridLayout::Auto: break;
  }
  return e.estimates() + "; raise --max-memory, use a coarser leaf size, or a machine with more memory";
}

// --metric, --param, --formats and --reader carry what these errors name.
std::string metric_list_line(const MetricListError& e) {
  switch (e.why) {
    case MetricListError::Why::empty_entry: return "--metric '" + e.list + "' has an empty entry";
    case MetricListError::Why::named_twice: return "--metric names '" + e.item + "' twice";
    case MetricListError::Why::empty: break;
  }
  return "--metric is empty; name a metric or its number";
}

std::string plugin_line(const std::exception& e) {
  if (auto* m = dynamic_cast<const MetricListError*>(&e)) return metric_list_line(*m);
  if (auto* p = dynamic_cast<const ParamSyntaxError*>(&e))
    return "--param '" + p->setting + "' is not of the form name=value";
  if (auto* p = dynamic_cast<const ParamNotANumber*>(&e))
    return "--param " + p->name + ": '" + p->value + "' is not a finite number";
  if (auto* p = dynamic_cast<const ParamOutOfRange*>(&e))
    return "--param " + p->name + "=" + p->value + " is out of range: it " + p->reason;
  if (auto* r = dynamic_cast<const NoReaderFor*>(&e))
    return "no reader for '" + r->source + "'" + (r->extension.empty() ? "" : " (extension ." + r->extension + ")") +
           "; readers found: " + r->readers + "; convert the file or name a reader with --reader";
  if (auto* f = dynamic_cast<const UnknownFormat*>(&e))
    return "unknown output format '" + f->format + "' in --formats; formats found: " + f->formats;
  return e.what();
}

}  // namespace

// An allocation the guards did not foresee failed: --max-memory set to what
// the machine can give makes them refuse up front instead.
const char* out_of_memory_line() {
  return "out of memory; set --max-memory to the memory this machine can give (the guards then refuse up front), "
         "or use a coarser leaf size or a region of interest";
}

std::string error_line(const std::exception& e) {
  if (dynamic_cast<const std::bad_alloc*>(&e)) return out_of_memory_line();
  if (auto* r = dynamic_cast<const PlanRefused*>(&e)) return refusal_line(*r);
  if (auto* l = dynamic_cast<const LayoutDoesNotFit*>(&e)) return layout_line(*l);
  if (auto* d = dynamic_cast<const DiskSpaceShort*>(&e))
    return std::string(d->what()) + "; free some space, write elsewhere (--out), or map fewer voxels (--roi, a coarser leaf)";
  return plugin_line(e);
}

std::string point_line(const PointOutsideGrid& e, const Vec3& at) {
  return "local: --at " + number_text(at.x) + " " + number_text(at.y) + " " + number_text(at.z) +
         " lies outside the target's grid [" + number_text(e.lo.x) + ", " + number_text(e.hi.x) + "] x [" +
         number_text(e.lo.y) + ", " + number_text(e.hi.y) + "] x [" + number_text(e.lo.z) + ", " +
         number_text(e.hi.z) +
         "] m (its occupied voxels grown by the gripper's margin); give a point on or near the target (see "
         "`graspmap info`)";
}

std::string point_line(const PointNotOnSurface& e, const Vec3& at) {
  const Vec3& c = e.nearest;
  return "the point (" + number_text(at.x) + ", " + number_text(at.y) + ", " + number_text(at.z) +
         ") is not in a surface voxel; the nearest surface voxel's centre is (" + exact_text(c.x) + ", " +
         exact_text(c.y) + ", " + exact_text(c.z) + ")";
}

}  // namespace graspmap
