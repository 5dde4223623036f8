// The wrench-resistance metric `wrench` (id 8, docs/metrics.md): the
// Ferrari-Canny epsilon of the jaw contacts' friction cones about the
// target's centre of mass (the L1 grasp wrench space, or with gws_linf=1 the
// L-infinity one), times the collision factor f, over a bound of epsilon
// (mu, or mu 2P for L-infinity). Built only
// with Qhull (plugins/CMakeLists.txt); CPU only (gpu_formula 0, and it reads
// contact geometry, which the cuda backend does not provide).
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <vector>

#include "thesis_metric.hpp"
#include "wrench/wrench_space.hpp"

namespace {

const gm_param_info kParams[] = {
    thesis::penalty,
    {"mu", 0.5, 0, 0, thesis::kPos, "wrench: friction coefficient of the contacts (> 0; the score's normaliser)"},
    {"cone_edges", 8, 3, 64, GM_PARAM_HAS_MIN | GM_PARAM_HAS_MAX | GM_PARAM_INTEGER,
     "wrench: edges of each contact's linearised friction cone"},
    {"torque_scale", 0, 0, 0, GM_PARAM_HAS_MIN,
     "wrench: metres a torque is divided by; 0 = the target's radius of gyration"},
    {"gws_linf", 0, 0, 1, GM_PARAM_HAS_MIN | GM_PARAM_HAS_MAX | GM_PARAM_INTEGER,
     "wrench: 1 = the L-infinity grasp wrench space (Minkowski sum of the contacts' cones), 0 = the L1 (their union)"},
};
enum { kPenalty, kMu, kConeEdges, kTorqueScale, kGwsLinf };

// The L-infinity sum has (m + 1)^K combinations of K contacts' m edges or
// none, and its hull's time grows faster still (docs/metrics.md 8: 4 contacts
// of 8 edges take about 4 s of CPU), so a candidate past 9^4 is refused
// rather than left running for minutes.
constexpr double kLinfMaxCombinations = 6561;

const char* const kTerms[] = {"epsilon", "contacts"};
enum { kEpsilon, kContacts, kTermCount };

void fail(const gm_score_args* a, const char* what) {
  if (a->err && a->err_len) std::snprintf(a->err, a->err_len, "%s", what);
}

int score_wrench(const gm_score_args* a) {
  try {
    const size_t covers = offsetof(gm_score_args, terms) + sizeof(double*);
    if (a->struct_size < covers || !a->contacts || !a->terms) {
      fail(a, "the wrench metric needs a host that passes contact geometry and metric terms (plugin ABI 2 with "
              "gm_score_args.contacts)");
      return GM_ERROR;
    }
    const gm_contact_geometry& g = *a->contacts;
    wrench::ConeSettings cone;
    cone.mu = a->params[kMu];
    cone.edges = uint32_t(a->params[kConeEdges]);
    cone.torque_scale = a->params[kTorqueScale] > 0 ? a->params[kTorqueScale] : g.radius_of_gyration;
    if (!(cone.torque_scale > 0) || !std::isfinite(cone.torque_scale)) {
      fail(a, "the wrench metric has no torque scale: the host knows no radius of gyration of the target; "
              "set --param torque_scale=METRES");
      return GM_ERROR;
    }
    const bool linf = a->params[kGwsLinf] != 0;
    // The bound of the normaliser (docs/metrics.md 6): L1 mu, L-infinity mu
    // for each of the 2P contacts a candidate can have.
    const double normaliser = linf ? cone.mu * 2.0 * double(a->ctx->pairs) : cone.mu;
    std::vector<double> points;
    for (size_t c = 0; c < a->count; ++c) {
      const gm_probes& p = a->probes[c];
      const std::vector<wrench::Contact> contacts = wrench::jaw_contacts(p);
      double* terms = a->terms + c * kTermCount;
      terms[kContacts] = double(contacts.size());
      const bool both_sides = !contacts.empty() && contacts.front().side == 0 && contacts.back().side == 1;
      const double f = gm_collision_factor(&p, a->params[kPenalty]);
      a->scores[c] = 0;
      if (!both_sides) {
        terms[kEpsilon] = 0;  // one jaw alone pushes the target away: no wrench is resisted
        continue;
      }
      if (!(f > 0)) {
        terms[kEpsilon] = std::numeric_limits<double>::quiet_NaN();  // not computed: the score is 0 either way
        continue;
      }
      const double combinations = std::pow(double(cone.edges) + 1, double(contacts.size()));
      if (linf && combinations > kLinfMaxCombinations) {
        char what[320];
        std::snprintf(what, sizeof what,
                      "--param gws_linf=1: a candidate has %zu jaw contacts, (cone_edges + 1)^%zu = %.0f "
                      "combinations; the L-infinity wrench space is computed up to %.0f (4 contacts of 8 edges); "
                      "use gws_linf=0 (L1), fewer cone_edges or a gripper with fewer rays",
                      contacts.size(), contacts.size(), combinations, kLinfMaxCombinations);
        fail(a, what);
        return GM_ERROR;
      }
      points.clear();
      wrench::cone_wrenches(contacts, g, a->contacts->frames[c], a->ctx->leaf, cone, points);
      const double eps = linf ? wrench::linf_epsilon(points, cone.edges) : wrench::ferrari_canny_epsilon(points);
      terms[kEpsilon] = eps;
      a->scores[c] = gm_clamp01(f * eps / normaliser);
    }
    return GM_OK;
  } catch (const std::exception& e) {
    fail(a, e.what());
    return GM_ERROR;
  }
}

const gm_metric kWrench = {sizeof(gm_metric),
                           "wrench",
                           "wrench resistance: Ferrari-Canny epsilon of the jaw contacts about the centre of mass",
                           8,
                           GM_NEEDS_REGION | GM_NEEDS_BODY | GM_NEEDS_RAYS | GM_NEEDS_CONTACTS,
                           uint32_t(sizeof kParams / sizeof kParams[0]),
                           kParams,
                           score_wrench,
                           GM_GPU_NONE,
                           kTermCount,
                           kTerms};

int register_wrench(const gm_registrar* r) { return r->add_metric(r->host, &kWrench); }

const gm_plugin_library_info kLibrary = {GM_ABI_VERSION, "wrench-metric", "1.0.0", register_wrench};
// The same name and number as kWrench (the host refuses the library otherwise).
GM_PLUGIN_MANIFEST(GM_MANIFEST_METRIC("wrench", 8));

}  // namespace

extern "C" GM_PLUGIN_EXPORT const gm_plugin_library_info* graspmap_plugin_info(void) { return &kLibrary; }
