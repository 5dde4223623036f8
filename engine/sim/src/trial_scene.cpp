#include "graspmap/sim/trial_scene.hpp"

#include <sstream>

namespace graspmap::sim {

namespace trial_scene_internal {

// Contacts: the gripper's geoms (type 1) touch the target's (affinity 1) and
// nothing else; contype / conaffinity of the target's geoms are set per trial.
constexpr const char* kGripperGeom = R"( contype="1" conaffinity="0")";

// Contacts arise where the jaws and the base touch the crop, a few boxes
// each (a box pair gives up to 8), not in proportion to the crop (jaws on a
// staircase of 2.5 mm voxels tilted 30 degrees make 33); condim 4 takes six
// pyramid rows a contact. MuJoCo 2.2.2 sizes dense njmax^2 arrays
// by these: an overflow is reported by the trial, never silently dropped.
constexpr int kMaxContacts = 400;
constexpr int kMaxConstraintRows = 6 * kMaxContacts + 64;

void box_geom(std::ostream& s, const Box& b, const char* indent) {
  s << indent << "<geom type=\"box\" pos=\"" << (b.lo.x + b.hi.x) / 2 << ' ' << (b.lo.y + b.hi.y) / 2 << ' '
    << (b.lo.z + b.hi.z) / 2 << "\" size=\"" << (b.hi.x - b.lo.x) / 2 << ' ' << (b.hi.y - b.lo.y) / 2 << ' '
    << (b.hi.z - b.lo.z) / 2 << '"' << kGripperGeom << "/>\n";
}

void header(std::ostream& s, const TrialProtocol& p) {
  s << "<mujoco model=\"graspmap capture trial\">\n"
    << "  <compiler angle=\"radian\"/>\n"
    << "  <option timestep=\"" << p.timestep
    << "\" gravity=\"0 0 0\" density=\"0\" viscosity=\"0\" integrator=\"Euler\" cone=\"pyramidal\"/>\n"
    << "  <size nconmax=\"" << kMaxContacts << "\" njmax=\"" << kMaxConstraintRows << "\"/>\n"
    << "  <default>\n"
    << "    <geom condim=\"4\" friction=\"" << p.friction << ' ' << p.torsion
    << " 0.0001\" solref=\"0.02 1\" solimp=\"0.9 0.95 0.001 0.5 2\" margin=\"0\" gap=\"0\"/>\n"
    << "  </default>\n";
}

// A jaw opens up to `beyond` past the region's face: room for the placement
// to relieve the overlaps it tolerates (capture_trial.cpp) without squeezing
// the target between the joint limits.
void jaw(std::ostream& s, const char* name, const std::vector<Box>& boxes, double axis, double beyond,
         double travel, const JawDrive& drive) {
  s << "    <body name=\"" << name << "\">\n"
    << "      <joint name=\"" << name << "\" type=\"slide\" axis=\"" << axis
    << " 0 0\" limited=\"true\" range=\"" << -beyond << ' ' << travel << "\" damping=\"" << drive.damping << "\" armature=\""
    << drive.reflected_mass << "\"/>\n";
  for (const Box& b : boxes) box_geom(s, b, "      ");
  s << "    </body>\n";
}

void target(std::ostream& s, const MassProperties& m, int target_boxes) {
  const auto& I = m.inertia;
  s << "    <body name=\"" << kTargetBody << "\">\n"
    << "      <freejoint/>\n"
    << "      <inertial pos=\"0 0 0\" mass=\"" << m.mass << "\" fullinertia=\"" << I[0][0] << ' ' << I[1][1] << ' '
    << I[2][2] << ' ' << I[0][1] << ' ' << I[0][2] << ' ' << I[1][2] << "\"/>\n";
  for (int g = 0; g < target_boxes; ++g)
    s << "      <geom type=\"box\" size=\"0.001 0.001 0.001\" contype=\"0\" conaffinity=\"0\"/>\n";
  s << "    </body>\n";
}

void drive(std::ostream& s, double grip_force) {
  s << "  <equality>\n"
    << "    <joint joint1=\"" << kPositiveJawBody << "\" joint2=\"" << kNegativeJawBody
    << "\" polycoef=\"0 1 0 0 0\"/>\n"
    << "  </equality>\n"
    << "  <actuator>\n";
  for (const char* j : {kNegativeJawBody, kPositiveJawBody})
    s << "    <motor joint=\"" << j << "\" ctrllimited=\"true\" ctrlrange=\"0 " << grip_force << "\"/>\n";
  s << "  </actuator>\n";
}

}  // namespace trial_scene_internal

JawDrive jaw_drive(const Gripper& gripper, const TrialProtocol& protocol) {
  JawDrive d;
  d.damping = protocol.grip_force * protocol.close_s / gripper.width;
  return d;
}

std::string trial_scene_xml(const Gripper& gripper, const GripperParts& parts, const MassProperties& mass,
                            const TrialProtocol& protocol, int target_boxes, double leaf) {
  using namespace trial_scene_internal;
  std::ostringstream s;
  s.precision(17);
  const JawDrive d = jaw_drive(gripper, protocol);
  header(s, protocol);
  s << "  <worldbody>\n";
  for (const Box& b : parts.fixed) box_geom(s, b, "    ");
  jaw(s, kNegativeJawBody, parts.negative_jaw, 1, leaf, gripper.width / 2, d);
  jaw(s, kPositiveJawBody, parts.positive_jaw, -1, leaf, gripper.width / 2, d);
  target(s, mass, target_boxes);
  s << "  </worldbody>\n";
  drive(s, protocol.grip_force);
  s << "</mujoco>\n";
  return s.str();
}

}  // namespace graspmap::sim
