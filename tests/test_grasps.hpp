#pragma once
// Grasps that several tests reason about in closed form.
#include <cmath>

#include "grasplmi/problem.hpp"

namespace test_grasps {

/// Four point contacts at a regular tetrahedron's vertices on the unit
/// sphere, pushing to the centre: equal normal forces are internal with no
/// tangential part, so the closure margin is mu / 4 however small mu is.
inline grasplmi::GraspProblem tetrahedron(double mu) {
  using namespace grasplmi;
  GraspProblem p;
  const double s = 1 / std::sqrt(3.0);
  for (const Vec3& v : {Vec3(s, s, s), Vec3(s, -s, -s), Vec3(-s, s, -s), Vec3(-s, -s, s)}) {
    Contact c;
    c.model = ContactModel::point_friction;
    c.position = v;
    c.frame = frame_from_normal(-v);
    c.mu = mu;
    p.contacts.push_back(c);
  }
  return p;
}

}  // namespace test_grasps
