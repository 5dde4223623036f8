// The maths of the wrench metric (docs/metrics.md): a candidate's jaw
// contacts, their linearised friction cones as wrenches about the centre of
// mass, and the Ferrari-Canny epsilon of their L1 grasp wrench space (the
// hull of the wrenches) or L-infinity one (the Minkowski sum of the contacts'
// cones), hulls by Qhull.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/plugin_abi.h"

namespace wrench {

// One contact: a surface voxel touched by the jaw rays of one side.
struct Contact {
  uint32_t side = 0;           // 0: the -x jaw (even rays), 1: the +x jaw
  uint32_t surface_index = 0;  // into gm_contact_geometry's surface arrays
};

// The candidate's contacts in their canonical order (side, then surface
// index), each (side, voxel) once: rays with has_normal only.
std::vector<Contact> jaw_contacts(const gm_probes& p);

struct ConeSettings {
  double mu = 0.5;            // friction coefficient
  uint32_t edges = 8;         // edges of the linearised cone
  double torque_scale = 1;    // metres; torques are divided by it
};

// Appends 6 numbers per cone edge of every contact (force x, y, z, then the
// torque about `centre` divided by the torque scale): the edge force of
// contact c is n + mu (cos(2 pi e / m) t1 + sin(2 pi e / m) t2), n the
// voxel's inward normal, t1 the candidate's binormal (else its approach)
// projected on the contact plane, t2 = n x t1; the contact point is the
// voxel's centre.
void cone_wrenches(const std::vector<Contact>& contacts, const gm_contact_geometry& g, const gm_frame& frame,
                   double leaf, const ConeSettings& cone, std::vector<double>& out);

// The radius of the largest origin-centred ball inside the convex hull of
// the 6-D points `w` (6 per point): 0 when the origin is outside it or on its
// boundary, or when the points span less than 6 dimensions. The points are
// sorted and their duplicates dropped first (`w` is reordered), so that any
// order of the same points gives the same bits.
double ferrari_canny_epsilon(std::vector<double>& w);

// The epsilon of the L-infinity grasp wrench space (docs/metrics.md 5): the
// hull of the Minkowski sum over the contacts of {0} and that contact's
// `edges` edge wrenches (each contact at most the grip force, independently),
// `w` as cone_wrenches writes it (`edges` points per contact, in contact
// order). The sum is built contact by contact, keeping only the vertices of
// its hull after each step; the contacts are taken in the order of their
// sorted points, so that any labelling of the same contacts gives the same
// bits. 0 when the L1 space's epsilon of the same points is 0 (the origin is
// inside one space exactly when it is inside the other).
double linf_epsilon(const std::vector<double>& w, uint32_t edges);

}  // namespace wrench
