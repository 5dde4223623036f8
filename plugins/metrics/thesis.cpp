// The seven thesis metrics (spec section 6), one library. Each metric's
// score is scoring.h's gm_thesis_score(ID, ...) with its parameters in that
// formula's order, so it declares gpu_formula = ID.
#include "thesis_metric.hpp"

namespace {

using namespace thesis;

const gm_param_info kM1[] = {reward, penalty};
const gm_param_info kM2[] = {penalty, normal_weight, angle_saturation};
const gm_param_info kM3[] = {reward, penalty, normal_weight, angle_saturation, m1_weight};
const gm_param_info kM4[] = {penalty, zero_crossing};
const gm_param_info kM5[] = {penalty, bin_steps, bin_saturation, coplanarity_weight};
const gm_param_info kM6[] = {reward, penalty, zero_crossing, m1_weight};
const gm_param_info kM7[] = {reward, penalty, bin_steps, bin_saturation, coplanarity_weight, m1_weight};

template <size_t N>
constexpr uint32_t count(const gm_param_info (&)[N]) {
  return uint32_t(N);
}

constexpr uint32_t kRays = kBoxNeeds | GM_NEEDS_RAYS;
constexpr uint32_t kNormals = kBoxNeeds | GM_NEEDS_RAYS | GM_NEEDS_NORMALS;

// In the order of their names, as `graspmap plugins` lists them.
const gm_metric kMetrics[] = {
    // M4, antipodal rays: each hit scores how square its contact is to the jaw.
    {sizeof(gm_metric), "antipodal", "M4 antipodal jaw rays", 4, kNormals, count(kM4), kM4, score<4>, 4, 0, nullptr},
    // M5, contact coplanarity: the depth profile of each jaw's contacts.
    {sizeof(gm_metric), "coplanarity", "M5 contact coplanarity of the jaw-ray depths", 5, kRays, count(kM5), kM5,
     score<5>, 5, 0, nullptr},
    // M2, contact-normal histogram: jaw contacts square to the closing direction.
    {sizeof(gm_metric), "normals", "M2 contact-normal histogram of the jaw-ray hits", 2, kNormals, count(kM2), kM2,
     score<2>, 2, 0, nullptr},
    // M1, voxel superimposition: occupied share of the region minus collisions.
    {sizeof(gm_metric), "superimposition",
     "M1 voxel superimposition (reward occupied region voxels, penalise collisions)", 1, kBoxNeeds, count(kM1), kM1,
     score<1>, 1, 0, nullptr},
    // M6 = a*M1 + (1-a)*M4.
    {sizeof(gm_metric), "superimposition+antipodal", "M6 superimposition + antipodal rays", 6, kNormals, count(kM6),
     kM6, score<6>, 6, 0, nullptr},
    // M7 = a*M1 + (1-a)*M5: the thesis's best performer and the default metric.
    {sizeof(gm_metric), "superimposition+coplanarity", "M7 superimposition + contact coplanarity (default)", 7, kRays,
     count(kM7), kM7, score<7>, 7, 0, nullptr},
    // M3 = a*M1 + (1-a)*M2.
    {sizeof(gm_metric), "superimposition+normals", "M3 superimposition + contact normals", 3, kNormals, count(kM3),
     kM3, score<3>, 3, 0, nullptr},
};

// A metric the host refuses (a name already loaded) leaves the others in.
int register_metrics(const gm_registrar* r) {
  for (const gm_metric& m : kMetrics) r->add_metric(r->host, &m);
  return GM_OK;
}

const gm_plugin_library_info kLibrary = {GM_ABI_VERSION, "thesis-metrics", "1.0.0", register_metrics};
// The same names and numbers as kMetrics (the host refuses the library otherwise).
GM_PLUGIN_MANIFEST(GM_MANIFEST_METRIC("antipodal", 4) GM_MANIFEST_METRIC("coplanarity", 5)
                       GM_MANIFEST_METRIC("normals", 2) GM_MANIFEST_METRIC("superimposition", 1)
                           GM_MANIFEST_METRIC("superimposition+antipodal", 6)
                               GM_MANIFEST_METRIC("superimposition+coplanarity", 7)
                                   GM_MANIFEST_METRIC("superimposition+normals", 3));

}  // namespace

extern "C" GM_PLUGIN_EXPORT const gm_plugin_library_info* graspmap_plugin_info(void) { return &kLibrary; }
