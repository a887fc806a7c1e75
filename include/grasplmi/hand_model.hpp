#pragma once
/// \file hand_model.hpp
/// A robot hand read from a URDF file: its kinematic tree, joint effort
/// limits and link inertias, and what the grasp model needs of it, the hand
/// Jacobian `J_h` of the contacts and the joint torques that hold the links
/// against gravity. Parsing is urdfdom's, kinematics and dynamics are KDL's;
/// neither appears in this header.
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "grasplmi/contact.hpp"
#include "grasplmi/grasp.hpp"

namespace grasplmi {

/// A rigid transform: `x_parent = rotation * x_child + position`.
struct Pose {
  Vec3 position = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  /// URDF's convention: `R = Rz(yaw) Ry(pitch) Rx(roll)`.
  static Pose from_xyz_rpy(const Vec3& xyz, const Vec3& rpy);
  Vec3 operator*(const Vec3& x) const { return rotation * x + position; }
  Pose inverse() const;
};

/// A URDF that cannot be used: missing or unreadable file, malformed XML,
/// a joint type the grasp model cannot take, an unknown link or joint name.
class HandModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A hand's kinematic tree with fixed, revolute, continuous and prismatic
/// joints. Joint vectors `q` follow `joint_names()`, which lists the moving
/// joints in the order the file declares them.
/// Cheap to copy (the tree is shared and immutable).
class HandModel {
 public:
  static HandModel from_urdf_file(const std::string& path);
  static HandModel from_urdf_string(const std::string& xml);

  const std::string& name() const;
  const std::string& root_link() const;
  const std::vector<std::string>& joint_names() const;
  int joints() const { return static_cast<int>(joint_names().size()); }
  /// Index of a moving joint in `joint_names()`, or -1.
  int joint_index(const std::string& joint) const;
  bool has_link(const std::string& link) const;
  /// The URDF's `<limit effort>` per joint; infinity where it gives none.
  const VecX& effort_limits() const;
  /// The URDF's position limits per joint (-inf/inf where none).
  const VecX& lower_limits() const;
  const VecX& upper_limits() const;

  /// Pose of a link's frame in the root frame at joint positions `q`.
  Pose link_pose(const std::string& link, const VecX& q) const;
  /// The 6 x n Jacobian `[v; w]` of the point `point` (root frame) moving
  /// with `link`: `v` its velocity, `w` the link's angular velocity, both
  /// in root-frame coordinates, per unit joint velocity.
  MatX point_jacobian(const std::string& link, const Vec3& point, const VecX& q) const;
  /// Its derivatives in the joint positions, the point held where it is
  /// (not carried by the link): entry k is d point_jacobian / d q_k.
  std::vector<MatX> point_jacobian_derivatives(const std::string& link, const Vec3& point, const VecX& q) const;
  /// Joint torques that hold the hand still at `q` under the acceleration
  /// of gravity `gravity` (root frame, m/s^2): inverse dynamics at rest.
  VecX gravity_torques(const VecX& q, const Vec3& gravity) const;
  /// d gravity_torques / d q: n x n, column k the derivative in q_k.
  MatX gravity_torques_derivative(const VecX& q, const Vec3& gravity) const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

/// Where a hand is and how it stands, in the grasp's object frame.
struct HandPlacement {
  Pose base_pose;                ///< the URDF root in the object frame
  VecX joint_positions;          ///< q, in `joint_names()` order
  std::optional<Vec3> gravity;   ///< object frame, m/s^2; none: no gravity on the hand
};

/// The grasp's hand (`J_h`, limits, `tau_ext`) for contacts touching the
/// hand's links: each contact's `link` names the link it lies on, or is
/// empty for a contact that is not on the hand (its rows of `J_h` are zero).
/// Row block `i` of `J_h` is `B_i' [R_i' v; R_i' w]` of the contact point
/// fixed on its link, so that `tau_h = J_h' x + tau_ext` (docs/problem-format.md, eq. 9).
/// Limits are `-effort..effort`; `tau_ext` holds the gravity torques, when
/// gravity is given. Throws HandModelError for an unknown link.
Hand hand_from_model(const HandModel& model, const HandPlacement& placement, const std::vector<Contact>& contacts);

}  // namespace grasplmi
