#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "grasplmi/contact.hpp"

using namespace grasplmi;

namespace {
void expect_orthonormal_right_handed(const ContactFrame& f) {
  EXPECT_NEAR(f.t1.norm(), 1.0, 1e-12);
  EXPECT_NEAR(f.t2.norm(), 1.0, 1e-12);
  EXPECT_NEAR(f.n.norm(), 1.0, 1e-12);
  EXPECT_NEAR(f.t1.dot(f.t2), 0.0, 1e-12);
  EXPECT_NEAR(f.t1.dot(f.n), 0.0, 1e-12);
  EXPECT_LT((f.t1.cross(f.t2) - f.n).norm(), 1e-12);
}
}  // namespace

TEST(ContactFrame, DefaultTangentIsLeastAlignedAxisWithXFirstOnTies) {
  const ContactFrame f = frame_from_normal(Vec3(0, 0, -2));
  EXPECT_LT((f.n - Vec3(0, 0, -1)).norm(), 1e-15);
  EXPECT_LT((f.t1 - Vec3(1, 0, 0)).norm(), 1e-15);  // x and y tie: x wins
  EXPECT_LT((f.t2 - Vec3(0, -1, 0)).norm(), 1e-15);
  const ContactFrame g = frame_from_normal(Vec3(1, 0, 0));
  EXPECT_LT((g.t1 - Vec3(0, 1, 0)).norm(), 1e-15);  // y and z tie: y wins
  const ContactFrame h = frame_from_normal(Vec3(0.9, 0.1, 0.3));
  // y is least aligned: t1 is y's projection.
  Vec3 n = Vec3(0.9, 0.1, 0.3).normalized();
  Vec3 t = Vec3::UnitY() - n.y() * n;
  EXPECT_LT((h.t1 - t.normalized()).norm(), 1e-14);
}

TEST(ContactFrame, TangentHintIsProjected) {
  const ContactFrame f = frame_from_normal(Vec3(0, 0, 1), Vec3(1, 1, 5));
  EXPECT_LT((f.t1 - Vec3(1, 1, 0).normalized()).norm(), 1e-14);
  expect_orthonormal_right_handed(f);
  EXPECT_THROW(frame_from_normal(Vec3(0, 0, 1), Vec3(0, 0, 3)), std::invalid_argument);
  EXPECT_THROW(frame_from_normal(Vec3(0, 0, 0)), std::invalid_argument);
}

TEST(ContactFrame, RandomNormalsGiveOrthonormalRightHandedFrames) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int i = 0; i < 500; ++i) {
    Vec3 n(g(rng), g(rng), g(rng));
    const ContactFrame f = frame_from_normal(n);
    expect_orthonormal_right_handed(f);
    EXPECT_LT((f.n - n.normalized()).norm(), 1e-14);
  }
}

TEST(SphereContact, MatchesSphericalCoordinatesAndPointsInward) {
  const SpherePoint s = sphere_contact(2.0, 0.3, 1.1);
  EXPECT_LT((s.position - 2.0 * Vec3(std::cos(0.3) * std::cos(1.1), std::cos(0.3) * std::sin(1.1), std::sin(0.3))).norm(), 1e-14);
  expect_orthonormal_right_handed(s.frame);
  EXPECT_LT((s.frame.n + s.position.normalized()).norm(), 1e-14);  // inward
  // t1 and t2 are the normalized partial derivatives (finite differences).
  const double h = 1e-6;
  Vec3 du = (sphere_contact(2.0, 0.3 + h, 1.1).position - sphere_contact(2.0, 0.3 - h, 1.1).position).normalized();
  Vec3 dv = (sphere_contact(2.0, 0.3, 1.1 + h).position - sphere_contact(2.0, 0.3, 1.1 - h).position).normalized();
  EXPECT_LT((s.frame.t1 - du).norm(), 1e-8);
  EXPECT_LT((s.frame.t2 - dv).norm(), 1e-8);
}

TEST(SphereContact, PaperFirstContactAndPoleLimit) {
  const SpherePoint s = sphere_contact(1.0, 0.0, 0.0);
  EXPECT_LT((s.frame.t1 - Vec3(0, 0, 1)).norm(), 1e-15);
  EXPECT_LT((s.frame.t2 - Vec3(0, 1, 0)).norm(), 1e-15);
  EXPECT_LT((s.frame.n - Vec3(-1, 0, 0)).norm(), 1e-15);
  const SpherePoint pole = sphere_contact(1.0, M_PI / 2, 0.4);
  EXPECT_LT((pole.frame.t2 - Vec3(-std::sin(0.4), std::cos(0.4), 0)).norm(), 1e-12);
  expect_orthonormal_right_handed(pole.frame);
  EXPECT_LT((pole.frame.n - Vec3(0, 0, -1)).norm(), 1e-12);
}

TEST(ContactModel, NamesSizesAndBases) {
  for (auto m : {ContactModel::frictionless, ContactModel::point_friction, ContactModel::soft_elliptic,
                 ContactModel::soft_linear}) {
    EXPECT_EQ(contact_model_from_string(to_string(m)), m);
    EXPECT_EQ(wrench_basis(m).cols(), wrench_size(m));
  }
  EXPECT_FALSE(contact_model_from_string("soft").has_value());
  EXPECT_EQ(lmi_block_size(ContactModel::soft_linear), 7);
  EXPECT_EQ(wrench_size(ContactModel::soft_linear), 4);
}
