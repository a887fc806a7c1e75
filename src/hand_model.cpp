// A hand from a URDF: urdfdom parses the file, the tree is rebuilt as a KDL
// tree (the mapping kdl_parser does in ROS, which Debian does not ship), and
// KDL's solvers give forward kinematics, Jacobians and inverse dynamics.
#include "grasplmi/hand_model.hpp"

#include <console_bridge/console.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>
#include <kdl/treejnttojacsolver.hpp>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <urdf_parser/urdf_parser.h>

namespace grasplmi {

Pose Pose::from_xyz_rpy(const Vec3& xyz, const Vec3& rpy) {
  Pose p;
  p.position = xyz;
  p.rotation = (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
                   .toRotationMatrix();
  return p;
}

Pose Pose::inverse() const {
  Pose p;
  p.rotation = rotation.transpose();
  p.position = -(p.rotation * position);
  return p;
}

namespace {

const double kInf = std::numeric_limits<double>::infinity();

/// urdfdom reports why a file is bad only through console_bridge's log; this
/// collects those lines while one parse runs so that the error can say why.
class LogCapture : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) lines_ += (lines_.empty() ? "" : "; ") + text;
  }
  const std::string& lines() const { return lines_; }

 private:
  std::string lines_;
};

std::mutex parse_mutex;  // console_bridge's handler is process-wide

/// The `name` attributes of the `<joint ...>` tags, in the file's order.
std::vector<std::string> joint_tag_names(const std::string& xml) {
  std::vector<std::string> names;
  for (size_t at = xml.find("<joint"); at != std::string::npos; at = xml.find("<joint", at + 6)) {
    const size_t end = xml.find('>', at);
    const char next = at + 6 < xml.size() ? xml[at + 6] : '>';
    if (end == std::string::npos || !(std::isspace(static_cast<unsigned char>(next)) || next == '/' || next == '>')) continue;
    const std::string tag = xml.substr(at, end - at);
    for (size_t n = tag.find("name"); n != std::string::npos; n = tag.find("name", n + 4)) {
      if (!std::isspace(static_cast<unsigned char>(tag[n - 1]))) continue;
      size_t q = n + 4;
      while (q < tag.size() && std::isspace(static_cast<unsigned char>(tag[q]))) ++q;
      if (q >= tag.size() || tag[q] != '=') continue;
      ++q;
      while (q < tag.size() && std::isspace(static_cast<unsigned char>(tag[q]))) ++q;
      if (q >= tag.size() || (tag[q] != '"' && tag[q] != '\'')) continue;
      const size_t close = tag.find(tag[q], q + 1);
      if (close == std::string::npos) break;
      names.push_back(tag.substr(q + 1, close - q - 1));
      break;
    }
  }
  return names;
}

urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& xml, std::string* why) {
  std::lock_guard<std::mutex> lock(parse_mutex);
  LogCapture capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    model.reset();
    *why = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (why->empty()) *why = capture.lines();
  return model;
}

KDL::Vector to_kdl(const urdf::Vector3& v) { return KDL::Vector(v.x, v.y, v.z); }

KDL::Frame to_kdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w), to_kdl(p.position));
}

KDL::RigidBodyInertia to_kdl(const urdf::InertialSharedPtr& in) {
  if (!in) return KDL::RigidBodyInertia::Zero();
  const KDL::Frame link_to_com = to_kdl(in->origin);
  // The URDF inertia is about the centre of mass, in the inertial frame's axes.
  const KDL::RigidBodyInertia at_com(in->mass, KDL::Vector::Zero(),
                                     KDL::RotationalInertia(in->ixx, in->iyy, in->izz, in->ixy, in->ixz, in->iyz));
  return link_to_com * at_com;
}

Vec3 to_eigen(const KDL::Vector& v) { return Vec3(v.x(), v.y(), v.z()); }

}  // namespace

struct HandModel::Impl {
  /// A moving joint and its URDF limits.
  struct JointInfo {
    std::string name;
    double effort, lower, upper;
  };

  std::string name;
  std::string root;
  std::vector<std::string> joints;
  std::map<std::string, int> joint_index;
  VecX effort, lower, upper;
  KDL::Tree tree;
  std::vector<int> ours_of_kdl;  // KDL numbers joints by its own walk: KDL index -> ours

  void add_children(const urdf::ModelInterface& model, const urdf::LinkConstSharedPtr& link,
                    std::vector<JointInfo>& moving) {
    for (const urdf::JointSharedPtr& j : link->child_joints) {
      const KDL::Frame parent_to_joint = to_kdl(j->parent_to_joint_origin_transform);
      const KDL::Vector axis = parent_to_joint.M * to_kdl(j->axis);
      KDL::Joint kj;
      switch (j->type) {
        case urdf::Joint::FIXED: kj = KDL::Joint(j->name, KDL::Joint::Fixed); break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS: kj = KDL::Joint(j->name, parent_to_joint.p, axis, KDL::Joint::RotAxis); break;
        case urdf::Joint::PRISMATIC: kj = KDL::Joint(j->name, parent_to_joint.p, axis, KDL::Joint::TransAxis); break;
        default:
          throw HandModelError("joint \"" + j->name +
                               "\": floating and planar joints are not supported (a hand's joints are fixed, revolute, "
                               "continuous or prismatic)");
      }
      const urdf::LinkConstSharedPtr child = model.getLink(j->child_link_name);
      if (!child) throw HandModelError("joint \"" + j->name + "\": child link \"" + j->child_link_name + "\" not found");
      tree.addSegment(KDL::Segment(child->name, kj, parent_to_joint, to_kdl(child->inertial)), link->name);
      if (j->type != urdf::Joint::FIXED) {
        const bool limited = j->limits && j->type != urdf::Joint::CONTINUOUS && j->limits->lower < j->limits->upper;
        moving.push_back({j->name, j->limits && j->limits->effort > 0 ? j->limits->effort : kInf,
                          limited ? j->limits->lower : -kInf, limited ? j->limits->upper : kInf});
      }
      add_children(model, child, moving);
    }
  }

  /// Joints in the order the file declares them (urdfdom hands children
  /// over sorted by name, joint_12 before joint_4), then the KDL mapping.
  void index_joints(const std::string& xml, std::vector<JointInfo> moving) {
    std::map<std::string, size_t> file_rank;
    for (const std::string& n : joint_tag_names(xml)) file_rank.emplace(n, file_rank.size());
    const auto rank = [&](const JointInfo& j) {
      const auto r = file_rank.find(j.name);
      return r == file_rank.end() ? file_rank.size() : r->second;  // unmatched: last, in the tree's order
    };
    std::stable_sort(moving.begin(), moving.end(), [&](const JointInfo& a, const JointInfo& b) { return rank(a) < rank(b); });
    const Eigen::Index n = static_cast<Eigen::Index>(moving.size());
    effort.resize(n);
    lower.resize(n);
    upper.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      joints.push_back(moving[i].name);
      joint_index[moving[i].name] = static_cast<int>(i);
      effort[i] = moving[i].effort;
      lower[i] = moving[i].lower;
      upper[i] = moving[i].upper;
    }
    ours_of_kdl.assign(tree.getNrOfJoints(), 0);
    for (const auto& [segment_name, element] : tree.getSegments()) {
      const KDL::Joint& j = GetTreeElementSegment(element).getJoint();
      if (j.getType() != KDL::Joint::Fixed) ours_of_kdl[GetTreeElementQNr(element)] = joint_index.at(j.getName());
    }
  }

  KDL::JntArray to_kdl_joints(const VecX& q) const {
    if (q.size() != static_cast<Eigen::Index>(joints.size()))
      throw HandModelError("expected " + std::to_string(joints.size()) + " joint positions, got " + std::to_string(q.size()));
    KDL::JntArray out(tree.getNrOfJoints());
    for (size_t c = 0; c < ours_of_kdl.size(); ++c) out(c) = q[ours_of_kdl[c]];
    return out;
  }

  /// The moving joints from the root to `link`, ours, root first.
  std::vector<int> chain_to(const std::string& link) const {
    std::vector<int> chain;
    for (auto it = tree.getSegments().find(link); it != tree.getSegments().end();) {
      const KDL::TreeElementType& element = it->second;
      const KDL::Joint& j = GetTreeElementSegment(element).getJoint();
      if (j.getType() != KDL::Joint::Fixed) chain.push_back(joint_index.at(j.getName()));
      if (it->first == root) break;
      it = GetTreeElementParent(element);
    }
    std::reverse(chain.begin(), chain.end());
    return chain;
  }
  void require_link(const std::string& link) const {
    if (!tree.getSegments().count(link)) throw HandModelError("unknown link \"" + link + "\"");
  }
};

HandModel HandModel::from_urdf_string(const std::string& xml) {
  std::string why;
  const urdf::ModelInterfaceSharedPtr model = parse_urdf(xml, &why);
  if (!model) throw HandModelError("not a valid URDF" + (why.empty() ? std::string() : ": " + why));
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw HandModelError("the URDF has no root link");
  auto impl = std::make_shared<Impl>();
  impl->name = model->getName();
  impl->root = root->name;
  impl->tree = KDL::Tree(root->name);
  std::vector<Impl::JointInfo> moving;
  impl->add_children(*model, root, moving);
  impl->index_joints(xml, std::move(moving));
  HandModel out;
  out.impl_ = std::move(impl);
  return out;
}

HandModel HandModel::from_urdf_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw HandModelError("no such file: " + path);
  std::ifstream f(path, std::ios::binary);
  if (!f) throw HandModelError("cannot read " + path);
  std::ostringstream s;
  s << f.rdbuf();
  try {
    return from_urdf_string(s.str());
  } catch (const HandModelError& e) {
    throw HandModelError(path + ": " + e.what());
  }
}

const std::string& HandModel::name() const { return impl_->name; }
const std::string& HandModel::root_link() const { return impl_->root; }
const std::vector<std::string>& HandModel::joint_names() const { return impl_->joints; }
const VecX& HandModel::effort_limits() const { return impl_->effort; }
const VecX& HandModel::lower_limits() const { return impl_->lower; }
const VecX& HandModel::upper_limits() const { return impl_->upper; }

int HandModel::joint_index(const std::string& joint) const {
  const auto it = impl_->joint_index.find(joint);
  return it == impl_->joint_index.end() ? -1 : it->second;
}

bool HandModel::has_link(const std::string& link) const { return impl_->tree.getSegments().count(link) > 0; }

Pose HandModel::link_pose(const std::string& link, const VecX& q) const {
  impl_->require_link(link);
  Pose out;
  if (link == impl_->root) return out;
  KDL::TreeFkSolverPos_recursive fk(impl_->tree);
  KDL::Frame f;
  if (fk.JntToCart(impl_->to_kdl_joints(q), f, link) < 0) throw HandModelError("forward kinematics failed for \"" + link + "\"");
  out.position = to_eigen(f.p);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.rotation(r, c) = f.M(r, c);
  return out;
}

MatX HandModel::point_jacobian(const std::string& link, const Vec3& point, const VecX& q) const {
  impl_->require_link(link);
  const int n = joints();
  MatX J = MatX::Zero(6, n);
  if (link == impl_->root) return J;
  KDL::TreeJntToJacSolver solver(impl_->tree);
  KDL::Jacobian jac(impl_->tree.getNrOfJoints());
  if (solver.JntToJac(impl_->to_kdl_joints(q), jac, link) < 0) throw HandModelError("Jacobian failed for \"" + link + "\"");
  // KDL's reference point is the link frame's origin; move it to the point.
  const Pose pose = link_pose(link, q);
  jac.changeRefPoint(KDL::Vector(point.x() - pose.position.x(), point.y() - pose.position.y(), point.z() - pose.position.z()));
  for (unsigned c = 0; c < jac.columns(); ++c)
    for (int r = 0; r < 6; ++r) J(r, impl_->ours_of_kdl[c]) = jac(r, c);
  return J;
}

namespace {
/// The twist bracket [xi_k, xi_j] of two Jacobian columns (v; w) taken at
/// one point: how column j turns as joint k moves everything beyond it.
Vec6 bracket(const MatX& J, int k, int j) {
  const Vec3 vk = J.col(k).head<3>(), wk = J.col(k).tail<3>(), vj = J.col(j).head<3>(), wj = J.col(j).tail<3>();
  Vec6 out;
  out << wk.cross(vj) - wj.cross(vk), wk.cross(wj);
  return out;
}
}  // namespace

std::vector<MatX> HandModel::point_jacobian_derivatives(const std::string& link, const Vec3& point, const VecX& q) const {
  const int n = joints();
  std::vector<MatX> d(n, MatX::Zero(6, n));
  if (link == impl_->root) return d;
  const MatX J = point_jacobian(link, point, q);
  // A joint k before j on the chain carries joint j's axis and origin with
  // it (the twist's adjoint action); a joint at or after j moves neither,
  // and the point stays put.
  const std::vector<int> chain = impl_->chain_to(link);
  for (size_t a = 0; a < chain.size(); ++a)
    for (size_t b = a + 1; b < chain.size(); ++b) d[chain[a]].col(chain[b]) = bracket(J, chain[a], chain[b]);
  return d;
}

MatX HandModel::gravity_torques_derivative(const VecX& q, const Vec3& gravity) const {
  // tau = -sum_l m_l J_l' g, J_l the velocity Jacobian of link l's centre
  // of mass c_l (carried by its link): column j of J_l is v_j(c_l), whose
  // derivative in q_k is w_k x v_j for k before j on the chain, w_j x v_k
  // for k at or after j (the second derivatives of c_l).
  const int n = joints();
  MatX d = MatX::Zero(n, n);
  for (const auto& [name, element] : impl_->tree.getSegments()) {
    const KDL::RigidBodyInertia& inertia = GetTreeElementSegment(element).getInertia();
    const double mass = inertia.getMass();
    if (name == impl_->root || !(mass > 0)) continue;
    const Pose pose = link_pose(name, q);
    const Vec3 com = pose * to_eigen(inertia.getCOG());
    const MatX J = point_jacobian(name, com, q);
    const std::vector<int> chain = impl_->chain_to(name);
    for (size_t a = 0; a < chain.size(); ++a)
      for (size_t b = 0; b < chain.size(); ++b) {
        const int k = chain[a], j = chain[b];
        const Vec3 dv = a < b ? Vec3(J.col(k).tail<3>().cross(J.col(j).head<3>()))
                              : Vec3(J.col(j).tail<3>().cross(J.col(k).head<3>()));
        d(j, k) -= mass * dv.dot(gravity);
      }
  }
  return d;
}

VecX HandModel::gravity_torques(const VecX& q, const Vec3& gravity) const {
  const unsigned nj = impl_->tree.getNrOfJoints();
  KDL::TreeIdSolver_RNE rne(impl_->tree, KDL::Vector(gravity.x(), gravity.y(), gravity.z()));
  KDL::JntArray zero(nj), torques(nj);
  const KDL::WrenchMap no_wrenches;
  if (rne.CartToJnt(impl_->to_kdl_joints(q), zero, zero, no_wrenches, torques) < 0)
    throw HandModelError("inverse dynamics failed");
  VecX out = VecX::Zero(joints());
  for (unsigned c = 0; c < nj; ++c) out[impl_->ours_of_kdl[c]] = torques(c);
  return out;
}

Hand hand_from_model(const HandModel& model, const HandPlacement& placement, const std::vector<Contact>& contacts) {
  const int n = model.joints();
  const int m = total_wrench_size(contacts);
  Hand hand;
  hand.joint_names = model.joint_names();
  hand.jacobian = MatX::Zero(m, n);
  hand.jacobian_dq.assign(n, MatX::Zero(m, n));
  hand.contact_twists.assign(contacts.size(), MatX());
  const Pose object_to_root = placement.base_pose.inverse();
  int row = 0;
  for (const Contact& c : contacts) {
    const int mi = c.size();
    if (!c.link.empty()) {  // point_jacobian refuses an unknown link
      const Vec3 point = object_to_root * c.position;
      const MatX J_root = model.point_jacobian(c.link, point, placement.joint_positions);
      // Root-frame velocities [v; w] into the object frame (R_base) and on
      // into the contact's rows: B' [R_i' v; R_i' w].
      const auto rotated = [n](const Mat3& R, const MatX& J) {
        MatX out(6, n);
        out.topRows<3>() = R * J.topRows<3>();
        out.bottomRows<3>() = R * J.bottomRows<3>();
        return out;
      };
      const Mat3 to_contact = c.frame.rotation().transpose() * placement.base_pose.rotation;
      const MatX Bt = wrench_basis(c.model).transpose();
      hand.jacobian.middleRows(row, mi) = Bt * rotated(to_contact, J_root);
      hand.contact_twists[&c - contacts.data()] = rotated(placement.base_pose.rotation, J_root);
      const std::vector<MatX> dJ = model.point_jacobian_derivatives(c.link, point, placement.joint_positions);
      for (int k = 0; k < n; ++k) hand.jacobian_dq[k].middleRows(row, mi) = Bt * rotated(to_contact, dJ[k]);
    }
    row += mi;
  }
  hand.tau_min = -model.effort_limits();
  hand.tau_max = model.effort_limits();
  hand.tau_ext = VecX::Zero(n);
  hand.tau_ext_dq = MatX::Zero(n, n);
  if (placement.gravity) {
    const Vec3 g_root = placement.base_pose.rotation.transpose() * *placement.gravity;
    hand.tau_ext = model.gravity_torques(placement.joint_positions, g_root);
    hand.tau_ext_dq = model.gravity_torques_derivative(placement.joint_positions, g_root);
  }
  return hand;
}

}  // namespace grasplmi
