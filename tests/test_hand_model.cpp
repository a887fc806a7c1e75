// Hands from URDF: a two-link planar finger worked out by hand, the Allegro
// hand against finite differences of its own forward kinematics, the
// example's contacts at the fingertips, bad URDFs refused by field, and the
// project's own Allegro model against the published one where that is at
// hand.
#include <gtest/gtest.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include <nlohmann/json.hpp>

#include "grasplmi/analysis.hpp"
#include "grasplmi/hand_model.hpp"
#include "grasplmi/problem.hpp"

using namespace grasplmi;

namespace {

const std::string kAllegro = std::string(GRASPLMI_SOURCE_DIR) + "/data/hands/allegro_hand_right.urdf";

// Two links of lengths 0.3 and 0.2 along x, revolute about z, masses 2 and 1
// with centres of mass at the links' middles, and a fixed tip at the end.
const double l1 = 0.3, l2 = 0.2, m1 = 2.0, m2 = 1.0;
const char* const kPlanarFinger = R"(<?xml version="1.0"?>
<robot name="planar_finger">
  <link name="base"/>
  <link name="link1">
    <inertial><origin xyz="0.15 0 0"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="link2">
    <inertial><origin xyz="0.1 0 0"/><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="tip"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="link1"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="5" velocity="1"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="link1"/><child link="link2"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/><child link="tip"/><origin xyz="0.2 0 0"/>
  </joint>
</robot>)";

Mat3 skew_part(const Mat3& M) { return 0.5 * (M - M.transpose()); }

/// Finite differences of a point fixed on `link`: its velocity, and the
/// link's angular velocity from the rotation's derivative.
MatX numeric_point_jacobian(const HandModel& hand, const std::string& link, const Vec3& point, const VecX& q) {
  const double h = 1e-6;
  const Pose at = hand.link_pose(link, q);
  const Vec3 local = at.inverse() * point;
  MatX J(6, hand.joints());
  for (int j = 0; j < hand.joints(); ++j) {
    VecX qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    const Pose P = hand.link_pose(link, qp), M = hand.link_pose(link, qm);
    J.block<3, 1>(0, j) = (P * local - M * local) / (2 * h);
    const Mat3 W = skew_part((P.rotation - M.rotation) / (2 * h) * at.rotation.transpose());
    J.block<3, 1>(3, j) = Vec3(W(2, 1), W(0, 2), W(1, 0));
  }
  return J;
}

}  // namespace

TEST(HandModel, PlanarFingerKinematicsAndGravityByHand) {
  const HandModel hand = HandModel::from_urdf_string(kPlanarFinger);
  ASSERT_EQ(hand.joint_names(), (std::vector<std::string>{"shoulder", "elbow"}));
  EXPECT_EQ(hand.effort_limits()[0], 5.0);
  EXPECT_TRUE(std::isinf(hand.effort_limits()[1]));  // continuous, no <limit>
  const double q1 = 0.4, q2 = -0.7;
  const VecX q = (VecX(2) << q1, q2).finished();
  const double c1 = std::cos(q1), s1 = std::sin(q1), c12 = std::cos(q1 + q2), s12 = std::sin(q1 + q2);

  const Vec3 tip(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12, 0);
  EXPECT_LT((hand.link_pose("tip", q).position - tip).norm(), 1e-12);

  MatX J_expected = MatX::Zero(6, 2);
  J_expected.block<2, 2>(0, 0) << -l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12;
  J_expected.row(5) << 1, 1;
  EXPECT_LT((hand.point_jacobian("tip", tip, q) - J_expected).norm(), 1e-12);
  // The same point seen from link2: same velocity, the link's rotation.
  EXPECT_LT((hand.point_jacobian("link2", tip, q) - J_expected).norm(), 1e-12);

  // Holding still under gravity -y: each joint carries the weight beyond it.
  const double g = 9.81;
  const VecX tau = hand.gravity_torques(q, Vec3(0, -g, 0));
  const double tau1 = m1 * g * (l1 / 2) * c1 + m2 * g * (l1 * c1 + (l2 / 2) * c12);
  const double tau2 = m2 * g * (l2 / 2) * c12;
  EXPECT_NEAR(tau[0], tau1, 1e-10);
  EXPECT_NEAR(tau[1], tau2, 1e-10);
}

TEST(HandModel, PlanarFingerHandJacobianInTheContactFrame) {
  const HandModel hand = HandModel::from_urdf_string(kPlanarFinger);
  const VecX q = (VecX(2) << 0.4, -0.7).finished();
  // The object frame is the finger base moved by (1, 2, 3) and turned 90
  // degrees about z; the tip pushes along the object's -x.
  HandPlacement place;
  place.base_pose = Pose::from_xyz_rpy(Vec3(1, 2, 3), Vec3(0, 0, M_PI / 2));
  place.joint_positions = q;
  place.gravity = Vec3(0, 0, -9.81);  // along the joint axes: no torque
  Contact c;
  c.model = ContactModel::point_friction;
  c.mu = 0.5;
  c.position = place.base_pose * hand.link_pose("tip", q).position;
  c.frame = frame_from_normal(Vec3(-1, 0, 0));
  c.link = "tip";
  Contact off_hand = c;  // a contact on something else than the hand
  off_hand.model = ContactModel::frictionless;
  off_hand.link.clear();
  const Hand h = hand_from_model(hand, place, {c, off_hand});
  ASSERT_EQ(h.jacobian.rows(), 4);
  ASSERT_EQ(h.jacobian.cols(), 2);
  const MatX Jv_root = hand.point_jacobian("tip", hand.link_pose("tip", q).position, q).topRows<3>();
  const MatX expected = c.frame.rotation().transpose() * place.base_pose.rotation * Jv_root;
  EXPECT_LT((h.jacobian.topRows<3>() - expected).norm(), 1e-12);
  EXPECT_EQ(h.jacobian.row(3).norm(), 0.0);
  EXPECT_LT(h.tau_ext.norm(), 1e-12);
  EXPECT_EQ(h.tau_max[0], 5.0);
  EXPECT_EQ(h.tau_min[0], -5.0);
  // Virtual work: a force f at the tip needs joint torques J' f.
  const Vec3 f_object(0.3, -1.2, 0.0);
  const VecX x = c.frame.rotation().transpose() * f_object;
  const VecX tau = h.jacobian.topRows<3>().transpose() * x;
  const VecX tau_direct = Jv_root.transpose() * (place.base_pose.rotation.transpose() * f_object);
  EXPECT_LT((tau - tau_direct).norm(), 1e-12);
}

TEST(HandModel, AllegroJacobiansMatchFiniteDifferences) {
  const HandModel hand = HandModel::from_urdf_file(kAllegro);
  ASSERT_EQ(hand.joints(), 16);
  EXPECT_EQ(hand.joint_names().front(), "joint_0");
  EXPECT_EQ(hand.joint_names().back(), "joint_15");
  for (int j = 0; j < 16; ++j) EXPECT_EQ(hand.effort_limits()[j], 0.7);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    VecX q(16);
    for (int j = 0; j < 16; ++j)
      q[j] = std::uniform_real_distribution<double>(hand.lower_limits()[j], hand.upper_limits()[j])(rng);
    for (const char* link : {"link_3_tip", "link_7_tip", "link_11_tip", "link_15_tip", "link_13", "palm_link"}) {
      const Vec3 point = hand.link_pose(link, q) * Vec3(0.004, -0.006, 0.01);
      const MatX J = hand.point_jacobian(link, point, q);
      const MatX J_fd = numeric_point_jacobian(hand, link, point, q);
      EXPECT_LT((J - J_fd).cwiseAbs().maxCoeff(), 1e-7) << link << " trial " << trial;
      // Each fingertip moves with its own finger's four joints only.
      if (std::string(link) == "link_7_tip") {
        EXPECT_EQ(J.leftCols(4).norm(), 0.0);
        EXPECT_GT(J.middleCols(4, 4).norm(), 0.01);
        EXPECT_EQ(J.rightCols(8).norm(), 0.0);
      }
    }
  }
}

TEST(HandModel, AllegroGravityTorquesAreTheGradientOfPotentialEnergy) {
  // Gravity torques are the gradient of the links' potential energy, so
  // their derivative (the potential's Hessian) must be symmetric; a wrong
  // frame, sign or reference point in the inertias breaks that.
  const HandModel hand = HandModel::from_urdf_file(kAllegro);
  VecX q = VecX::Zero(16);
  q << 0.1, 0.5, 0.4, 0.3, 0, 0.6, 0.2, 0.1, -0.1, 0.3, 0.9, 0.4, 1.0, 0.4, 0.5, 0.3;
  const Vec3 g(0.3, -2.0, -9.5);
  const VecX tau = hand.gravity_torques(q, g);
  const double h = 1e-6;
  MatX H(16, 16);
  for (int j = 0; j < 16; ++j) {
    VecX qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    H.col(j) = (hand.gravity_torques(qp, g) - hand.gravity_torques(qm, g)) / (2 * h);
  }
  EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT(tau.norm(), 1e-3);
  // A finger's joints carry only the links beyond them: the thumb's torques
  // do not change when another finger moves.
  VecX q2 = q;
  q2.segment(4, 4).setConstant(0.8);
  EXPECT_LT((hand.gravity_torques(q2, g).tail(4) - tau.tail(4)).norm(), 1e-14);
  EXPECT_LT((hand.gravity_torques(q, Vec3::Zero())).norm(), 1e-15);
}

TEST(HandModel, JointDerivativesMatchFiniteDifferences) {
  // d J / d q at a point held in place, and d tau_gravity / d q, against
  // central differences of point_jacobian and gravity_torques themselves
  // (in closed form: twist brackets and the centres of mass' second
  // derivatives), on every finger of the Allegro hand.
  const HandModel hand = HandModel::from_urdf_file(kAllegro);
  VecX q = VecX::Zero(16);
  q << 0.1, 0.5, 0.4, 0.3, 0, 0.6, 0.2, 0.1, -0.1, 0.3, 0.9, 0.4, 1.0, 0.4, 0.5, 0.3;
  const double h = 1e-6;
  double largest = 0;
  for (const char* tip : {"link_3_tip", "link_7_tip", "link_11_tip", "link_15_tip", "link_2"}) {
    const Vec3 point = hand.link_pose(tip, q) * Vec3(0.004, -0.003, 0.006);
    const std::vector<MatX> d = hand.point_jacobian_derivatives(tip, point, q);
    ASSERT_EQ(d.size(), 16u);
    for (int k = 0; k < 16; ++k) {
      VecX qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      const MatX numeric = (hand.point_jacobian(tip, point, qp) - hand.point_jacobian(tip, point, qm)) / (2 * h);
      EXPECT_LT((d[k] - numeric).cwiseAbs().maxCoeff(), 1e-8) << tip << " q_" << k;
      largest = std::max(largest, numeric.cwiseAbs().maxCoeff());
    }
  }
  EXPECT_GT(largest, 0.01);
  const Vec3 g(0.3, -2.0, -9.5);
  const MatX D = hand.gravity_torques_derivative(q, g);
  for (int k = 0; k < 16; ++k) {
    VecX qp = q, qm = q;
    qp[k] += h;
    qm[k] -= h;
    const VecX numeric = (hand.gravity_torques(qp, g) - hand.gravity_torques(qm, g)) / (2 * h);
    EXPECT_LT((D.col(k) - numeric).cwiseAbs().maxCoeff(), 1e-8 * (1 + numeric.norm())) << "q_" << k;
  }
  EXPECT_GT(D.norm(), 1e-3);
}

TEST(HandModel, AllegroExampleContactsSitOnTheFingertips) {
  const HandModel hand = HandModel::from_urdf_file(kAllegro);
  for (const char* name : {"allegro_sphere_0.2kg.json", "allegro_sphere_2kg.json"}) {
    const std::string path = std::string(GRASPLMI_SOURCE_DIR) + "/examples/" + name;
    const GraspProblem p = load_problem(path);
    std::ifstream f(path);
    const nlohmann::json doc = nlohmann::json::parse(f);
    const auto& jh = doc["hand"];
    VecX q = VecX::Zero(16);
    for (auto it = jh["joint_positions"].begin(); it != jh["joint_positions"].end(); ++it)
      q[hand.joint_index(it.key())] = it.value().get<double>();
    const auto v3 = [](const nlohmann::json& a) { return Vec3(a[0].get<double>(), a[1].get<double>(), a[2].get<double>()); };
    const Pose base = Pose::from_xyz_rpy(v3(jh["base_pose"]["position"]), v3(jh["base_pose"]["rpy"]));
    // Each contact lies on its tip's 12 mm collision sphere, the normal
    // pointing from the tip's centre into the object.
    for (const Contact& c : p.contacts) {
      const Vec3 tip = base * hand.link_pose(c.link, q).position;
      EXPECT_LT((tip - (c.position - 0.012 * c.frame.n)).norm(), 1e-9) << name << " " << c.link;
    }
    EXPECT_EQ(p.hand->joint_names, hand.joint_names());
  }
}

TEST(HandModel, AllegroExampleLimitsDecideFeasibility) {
  const std::string dir = std::string(GRASPLMI_SOURCE_DIR) + "/examples/";
  const GraspProblem light = load_problem(dir + "allegro_sphere_0.2kg.json");
  const GraspResult yes = force_feasibility(light);
  ASSERT_EQ(yes.feasible, true);
  ASSERT_TRUE(yes.tau);
  // The found forces keep every joint within its 0.7 Nm.
  EXPECT_LE(yes.tau->cwiseAbs().maxCoeff(), 0.7 + 1e-9);
  EXPECT_LT((light.hand->joint_efforts(yes.x.value()) - *yes.tau).norm(), 1e-12);

  GraspProblem heavy = load_problem(dir + "allegro_sphere_2kg.json");
  const GraspResult no = force_feasibility(heavy);
  EXPECT_EQ(no.feasible, false);
  EXPECT_TRUE(no.certificate);
  // The limits, not the cones, make it infeasible: without them it holds.
  heavy.hand->tau_min.setConstant(-std::numeric_limits<double>::infinity());
  heavy.hand->tau_max.setConstant(std::numeric_limits<double>::infinity());
  EXPECT_EQ(force_feasibility(heavy).feasible, true);

  // Optimization with the real limits succeeds on the light load.
  const GraspResult opt = force_optimization(light, light.objective_or_default());
  EXPECT_EQ(opt.status, solver::Status::optimal);
  EXPECT_LE(opt.tau->cwiseAbs().maxCoeff(), 0.7);
  EXPECT_LT(opt.equilibrium_residual, 1e-8);
}

TEST(HandModel, GradientInTheJointPositionsMatchesFiniteDifferences) {
  // The feasibility margin and max_margin's optimum of the example, whose
  // effort rows move with q through J_h(q) and the gravity torques, against
  // central differences of the value with the file's joint positions moved
  // (the contacts staying where they are); and the sensitivity of x* and
  // of tau = J_h(q)' x* + tau_ext(q) in q the same way; then the margin's
  // gradient, and tau's, in the contacts' positions and normals, which J_h
  // follows.
  const std::string dir = std::string(GRASPLMI_SOURCE_DIR) + "/examples/";
  std::ifstream f(dir + "allegro_sphere_0.2kg.json");
  const nlohmann::json doc = nlohmann::json::parse(f);
  const GraspProblem p = parse_problem(doc.dump(), nullptr, dir);
  ASSERT_TRUE(p.hand && p.hand->jacobian_dq.size() == 16);
  const auto at = [&](const std::string& joint, double d) {
    nlohmann::json moved = doc;
    moved["hand"]["joint_positions"][joint] = moved["hand"]["joint_positions"].value(joint, 0.0) + d;
    return parse_problem(moved.dump(), nullptr, dir);
  };
  AnalysisOptions exact;
  solver::Settings s;
  s.abstol = s.reltol = 1e-13;
  exact.settings = s;
  AnalysisOptions o;  // (the default tolerance: the gradient polishes its point)
  o.gradient = true;
  o.force_jacobian = true;
  const double h = 1e-5;
  int nonzero = 0;
  for (const bool feasibility : {true, false}) {
    const Objective margin{ObjectiveType::max_margin, {1, 1, 1, 1}};
    const auto run = [&](const GraspProblem& q, const AnalysisOptions& with) {
      return feasibility ? force_feasibility(q, with) : force_optimization(q, margin, with);
    };
    const GraspResult r = run(p, o);
    ASSERT_TRUE(r.gradient && r.gradient->differentiable) << feasibility;
    const VecX& g = r.gradient->joint_positions;
    ASSERT_EQ(g.size(), 16);
    const std::vector<std::string>& names = p.hand->joint_names;
    for (int k = 0; k < 16; ++k) {
      const GraspResult up = run(at(names[k], h), exact), down = run(at(names[k], -h), exact);
      const double value_up = feasibility ? *up.margin : *up.objective, value_down = feasibility ? *down.margin : *down.objective;
      const double numeric = (value_up - value_down) / (2 * h);
      EXPECT_NEAR(g[k], numeric, 1e-5 * std::abs(numeric) + 1e-7) << names[k];
      nonzero += std::abs(numeric) > 1e-4;
      const VecX dx = (*up.x - *down.x) / (2 * h);
      for (size_t i = 0; i < r.force_jacobian.size(); ++i)
        EXPECT_NEAR(r.force_jacobian[i].joint_positions[k], dx[i], 1e-4 * std::abs(dx[i]) + 1e-5) << names[k] << " x_" << i;
      const VecX dtau = (*up.tau - *down.tau) / (2 * h);
      ASSERT_EQ(r.tau_jacobian.size(), 16u);
      for (int l = 0; l < 16; ++l)
        EXPECT_NEAR(r.tau_jacobian[l].joint_positions[k], dtau[l], 1e-4 * std::abs(dtau[l]) + 1e-6) << names[k] << " tau_" << l;
    }
  }
  EXPECT_GT(nonzero, 8);

  // The contacts' positions and normals: J_h follows them (its point on the
  // link, its frame), so the effort rows see them too.
  const auto contact_moved = [&](int i, const Vec3& position, const Vec3& normal) {
    nlohmann::json moved = doc;
    moved["contacts"][i]["position"] = {position.x(), position.y(), position.z()};
    moved["contacts"][i]["normal"] = {normal.x(), normal.y(), normal.z()};
    return parse_problem(moved.dump(), nullptr, dir);
  };
  const GraspResult r = force_feasibility(p, o);
  ASSERT_TRUE(r.gradient && r.gradient->differentiable);
  int hand_terms = 0;
  for (int i = 0; i < 4; ++i) {
    const Contact& c = p.contacts[i];
    for (int a = 0; a < 3; ++a) {
      const Vec3 e = Vec3::Unit(a);
      const GraspResult up = force_feasibility(contact_moved(i, c.position + h * e, c.frame.n), exact);
      const GraspResult down = force_feasibility(contact_moved(i, c.position - h * e, c.frame.n), exact);
      const double numeric = (*up.margin - *down.margin) / (2 * h);
      EXPECT_NEAR(r.gradient->position(i, a), numeric, 1e-5 * std::abs(numeric) + 1e-7) << "position " << i << a;
      // tau = J_h' x* + tau_ext: through x* and through J_h's own point
      const VecX dtau = (*up.tau - *down.tau) / (2 * h);
      for (int l = 0; l < 16; ++l)
        EXPECT_NEAR(r.tau_jacobian[l].position(i, a), dtau[l], 1e-4 * std::abs(dtau[l]) + 1e-6)
            << "tau_" << l << " in position " << i << a;
    }
    for (const Vec3& t : {c.frame.t1, c.frame.t2}) {
      const double numeric =
          (*force_feasibility(contact_moved(i, c.position, std::cos(h) * c.frame.n + std::sin(h) * t), exact).margin -
           *force_feasibility(contact_moved(i, c.position, std::cos(h) * c.frame.n - std::sin(h) * t), exact).margin) /
          (2 * h);
      EXPECT_NEAR(r.gradient->normal.row(i).dot(t), numeric, 1e-5 * std::abs(numeric) + 1e-7) << "normal " << i;
    }
  }
  // (the hand's part is not negligible: without it the rows differ)
  GraspProblem fixed_hand = p;
  fixed_hand.hand->contact_twists.clear();
  const GraspResult without = force_feasibility(fixed_hand, o);
  hand_terms = (without.gradient->position - r.gradient->position).cwiseAbs().maxCoeff() > 1e-3;
  EXPECT_TRUE(hand_terms);
}

TEST(HandModel, BadUrdfsAreRefusedByField) {
  const auto field_of = [](const std::string& json_text, const std::string& base = "") {
    try {
      parse_problem(json_text, nullptr, base);
    } catch (const ProblemError& e) {
      return e.field() + " | " + e.what();
    }
    return std::string("accepted");
  };
  const std::string contact = R"({"model": "point_friction", "position": [0,0,0], "normal": [0,0,1], "mu": 0.5, "link": "link_3_tip"})";
  const auto problem = [&](const std::string& hand, const std::string& c) {
    return R"({"contacts": [)" + c + R"(], "hand": )" + hand + "}";
  };
  EXPECT_EQ(field_of(problem(R"({"urdf": "no/such/hand.urdf"})", contact)).rfind("hand.urdf | hand.urdf: no such file", 0), 0u);
  const std::string bad_xml = ::testing::TempDir() + "/bad.urdf";
  std::ofstream(bad_xml) << "<robot name=\"x\"><link name=\"a\"></robot>";
  EXPECT_EQ(field_of(problem(R"({"urdf": ")" + bad_xml + R"("})", contact)).rfind("hand.urdf |", 0), 0u);
  EXPECT_EQ(field_of(problem(R"({"urdf": ")" + kAllegro + R"(", "joint_positions": {"joint_99": 0.1}})", contact))
                .rfind("hand.joint_positions.joint_99 |", 0),
            0u);
  const std::string unknown_link = R"({"model": "point_friction", "position": [0,0,0], "normal": [0,0,1], "mu": 0.5, "link": "thumb"})";
  EXPECT_EQ(field_of(problem(R"({"urdf": ")" + kAllegro + R"("})", unknown_link)).rfind("contacts[0].link |", 0), 0u);
  EXPECT_EQ(field_of(problem(R"({"urdf": ")" + kAllegro + R"(", "jacobian": [[1]]})", contact)).rfind("hand |", 0), 0u);
  EXPECT_EQ(field_of(problem(R"({"urdf": ")" + kAllegro + R"(", "gravity": [0, 0]})", contact)).rfind("hand.gravity |", 0), 0u);
  EXPECT_EQ(field_of(problem(R"({"urdf": ")" + kAllegro + R"(", "base_pose": {"rpy": "up"}})", contact))
                .rfind("hand.base_pose.rpy |", 0),
            0u);
  // A relative path is read from the problem's folder.
  EXPECT_EQ(field_of(problem(R"({"urdf": "allegro_hand_right.urdf"})", contact),
                     std::string(GRASPLMI_SOURCE_DIR) + "/data/hands"),
            "accepted");
}

TEST(HandModel, FileOverridesLimitsAndAddsItsOwnLoad) {
  const std::string text = R"({"contacts": [{"model": "point_friction", "position": [0,0,0], "normal": [0,0,1], "mu": 0.5,
      "link": "link_3_tip"}], "hand": {"urdf": ")" + kAllegro + R"(", "tau_max": 2.0, "tau_ext": 0.5, "gravity": [0, 0, -9.81],
      "joint_positions": {"joint_1": 0.5}}})";
  const GraspProblem p = parse_problem(text);
  const HandModel hand = HandModel::from_urdf_file(kAllegro);
  VecX q = VecX::Zero(16);
  q[1] = 0.5;
  EXPECT_EQ(p.hand->tau_max, VecX::Constant(16, 2.0));
  EXPECT_EQ(p.hand->tau_min, VecX::Constant(16, -0.7));
  EXPECT_LT((p.hand->tau_ext - (hand.gravity_torques(q, Vec3(0, 0, -9.81)).array() + 0.5).matrix()).norm(), 1e-14);
  EXPECT_EQ(p.hand->joint_names, hand.joint_names());
}

namespace {

void expect_same_pose(const urdf::Pose& a, const urdf::Pose& b, const std::string& what) {
  EXPECT_DOUBLE_EQ(a.position.x, b.position.x) << what;
  EXPECT_DOUBLE_EQ(a.position.y, b.position.y) << what;
  EXPECT_DOUBLE_EQ(a.position.z, b.position.z) << what;
  double ax, ay, az, aw, bx, by, bz, bw;
  a.rotation.getQuaternion(ax, ay, az, aw);
  b.rotation.getQuaternion(bx, by, bz, bw);
  EXPECT_NEAR(std::abs(ax * bx + ay * by + az * bz + aw * bw), 1.0, 1e-15) << what;
}

}  // namespace

TEST(HandModel, OwnAllegroHasThePublishedKinematicsLimitsAndMasses) {
  // The published model, where GRASPLMI_ALLEGRO_REFERENCE names a copy of
  // it (a clone on its own has none, and then this one check is skipped:
  // every other test uses only data/hands/).
  const char* given = std::getenv("GRASPLMI_ALLEGRO_REFERENCE");
  if (!given || !*given)
    GTEST_SKIP() << "skipped: set GRASPLMI_ALLEGRO_REFERENCE to a copy of the published allegro_hand_right.urdf "
                    "to compare data/hands/ against it";
  const std::string published = given;
  if (!std::filesystem::exists(published))
    GTEST_SKIP() << "skipped: GRASPLMI_ALLEGRO_REFERENCE names " << published << ", which does not exist";
  auto read = [](const std::string& path) {
    std::ifstream in(path);
    const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return urdf::parseURDF(xml);
  };
  const urdf::ModelInterfaceSharedPtr own = read(kAllegro), ref = read(published);
  ASSERT_TRUE(own && ref);
  ASSERT_EQ(own->links_.size(), ref->links_.size());
  ASSERT_EQ(own->joints_.size(), ref->joints_.size());
  for (const auto& [name, link] : ref->links_) {
    const urdf::LinkConstSharedPtr mine = own->getLink(name);
    ASSERT_TRUE(mine) << "link " << name;
    ASSERT_EQ(bool(mine->inertial), bool(link->inertial)) << "link " << name;
    if (!link->inertial) continue;
    const urdf::Inertial &a = *mine->inertial, &b = *link->inertial;
    EXPECT_DOUBLE_EQ(a.mass, b.mass) << "mass of " << name;
    expect_same_pose(a.origin, b.origin, "centre of mass of " + name);
    for (auto [x, y] : {std::pair{a.ixx, b.ixx}, {a.ixy, b.ixy}, {a.ixz, b.ixz}, {a.iyy, b.iyy}, {a.iyz, b.iyz}, {a.izz, b.izz}})
      EXPECT_DOUBLE_EQ(x, y) << "inertia of " << name;
  }
  for (const auto& [name, joint] : ref->joints_) {
    const urdf::JointConstSharedPtr mine = own->getJoint(name);
    ASSERT_TRUE(mine) << "joint " << name;
    EXPECT_EQ(mine->type, joint->type) << name;
    EXPECT_EQ(mine->parent_link_name, joint->parent_link_name) << name;
    EXPECT_EQ(mine->child_link_name, joint->child_link_name) << name;
    expect_same_pose(mine->parent_to_joint_origin_transform, joint->parent_to_joint_origin_transform, "origin of " + name);
    EXPECT_DOUBLE_EQ(mine->axis.x, joint->axis.x) << name;
    EXPECT_DOUBLE_EQ(mine->axis.y, joint->axis.y) << name;
    EXPECT_DOUBLE_EQ(mine->axis.z, joint->axis.z) << name;
    ASSERT_EQ(bool(mine->limits), bool(joint->limits)) << name;
    if (joint->limits) {
      EXPECT_DOUBLE_EQ(mine->limits->lower, joint->limits->lower) << name;
      EXPECT_DOUBLE_EQ(mine->limits->upper, joint->limits->upper) << name;
      EXPECT_DOUBLE_EQ(mine->limits->effort, joint->limits->effort) << name;
      EXPECT_DOUBLE_EQ(mine->limits->velocity, joint->limits->velocity) << name;
    }
  }

  // Forward kinematics and gravity torques at 100 random joint positions
  // within the limits: every link's pose, and the masses' effect, to 1e-9.
  const HandModel mine = HandModel::from_urdf_file(kAllegro), theirs = HandModel::from_urdf_file(published);
  ASSERT_EQ(mine.joint_names(), theirs.joint_names());
  ASSERT_EQ(mine.effort_limits(), theirs.effort_limits());
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int trial = 0; trial < 100; ++trial) {
    VecX q(mine.joints());
    for (int j = 0; j < q.size(); ++j)
      q[j] = mine.lower_limits()[j] + unit(rng) * (mine.upper_limits()[j] - mine.lower_limits()[j]);
    for (const auto& [name, link] : ref->links_) {
      const Pose a = mine.link_pose(name, q), b = theirs.link_pose(name, q);
      EXPECT_LT((a.position - b.position).norm(), 1e-9) << name << " at trial " << trial;
      EXPECT_LT((a.rotation - b.rotation).norm(), 1e-9) << name << " at trial " << trial;
    }
    const Vec3 g(unit(rng) - 0.5, unit(rng) - 0.5, -9.81);
    EXPECT_LT((mine.gravity_torques(q, g) - theirs.gravity_torques(q, g)).norm(), 1e-9) << "trial " << trial;
  }
}
