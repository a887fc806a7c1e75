// Properties of the friction cones over many random vectors: the LMI block,
// its closed-form margin, the SOC pieces and the cone formula must agree.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "grasplmi/friction_cone.hpp"

using namespace grasplmi;

namespace {
std::vector<FrictionCone> cones() {
  return {FrictionCone(ContactModel::frictionless, 0, 0), FrictionCone(ContactModel::point_friction, 0.4, 0),
          FrictionCone(ContactModel::point_friction, 1.7, 0), FrictionCone(ContactModel::soft_elliptic, 0.632, 0.669),
          FrictionCone(ContactModel::soft_elliptic, 1.3, 0.05), FrictionCone(ContactModel::soft_linear, 0.5, 0.2),
          FrictionCone(ContactModel::soft_linear, 0.9, 1.4)};
}
double lambda_min(const MatX& P) { return Eigen::SelfAdjointEigenSolver<MatX>(P).eigenvalues().minCoeff(); }
}  // namespace

TEST(FrictionCone, LmiBlockIsTheSpecsMatrix) {
  FrictionCone pc(ContactModel::point_friction, 0.4, 0);
  VecX x(3);
  x << 1, 2, 3;
  MatX P(3, 3);
  P << 1.2, 0, 1, 0, 1.2, 2, 1, 2, 1.2;
  EXPECT_LT((pc.lmi_block(x) - P).norm(), 1e-15);

  FrictionCone se(ContactModel::soft_elliptic, 0.5, 0.25);
  VecX y(4);
  y << 1, 2, 3, 4;
  MatX S(4, 4);
  S << 3, 0, 0, 2, 0, 3, 0, 4, 0, 0, 3, 16, 2, 4, 16, 3;
  EXPECT_LT((se.lmi_block(y) - S).norm(), 1e-14);

  FrictionCone sl(ContactModel::soft_linear, 0.5, 0.25);
  MatX L = MatX::Zero(7, 7);
  const double d = 0.5 * (3 + 4 / 0.25), s = 0.5 * (3 - 4 / 0.25);
  L(0, 0) = 3;
  L.block(1, 1, 3, 3) << d, 0, 1, 0, d, 2, 1, 2, d;
  L.block(4, 4, 3, 3) << s, 0, 1, 0, s, 2, 1, 2, s;
  EXPECT_LT((sl.lmi_block(y) - L).norm(), 1e-14);
}

TEST(FrictionCone, PsdExactlyWhenInsideAndMarginIsLambdaMin) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  int inside = 0, outside = 0;
  for (const auto& cone : cones()) {
    for (int trial = 0; trial < 4000; ++trial) {
      VecX x(cone.wrench_size());
      for (int j = 0; j < x.size(); ++j) x[j] = g(rng);
      x[cone.model == ContactModel::frictionless ? 0 : 2] += 1.0;  // about half inside
      const MatX P = cone.lmi_block(x);
      const double lmin = lambda_min(P);
      EXPECT_NEAR(cone.margin(x), lmin, 1e-12 * (1 + x.norm()));
      const bool psd = lmin >= 0;
      // Away from the boundary the two tests must agree exactly.
      if (std::abs(lmin) > 1e-9) {
        EXPECT_EQ(cone.contains(x), psd) << to_string(cone.model) << " x=" << x.transpose();
        (psd ? inside : outside)++;
      }
      // The SOC pieces: inside iff every piece satisfies a >= ||u||.
      bool soc = true;
      for (const auto& p : cone.pieces()) soc = soc && arrow_margin(p.map * x) >= 0;
      if (std::abs(lmin) > 1e-9) EXPECT_EQ(soc, psd);
      if (lmin > 1e-9) {
        EXPECT_NEAR(cone.log_det(x), std::log(P.determinant()), 1e-9 * (1 + std::abs(std::log(P.determinant()))));
      } else {
        EXPECT_EQ(cone.log_det(x), -std::numeric_limits<double>::infinity());
      }
    }
  }
  EXPECT_GT(inside, 3000);
  EXPECT_GT(outside, 3000);
}

TEST(FrictionCone, BoundaryPointsHaveZeroMargin) {
  // x on the boundary of each cone: the margin is 0 and P is singular.
  FrictionCone pc(ContactModel::point_friction, 0.5, 0);
  VecX x(3);
  x << 0.3, 0.4, 1.0;  // ||t|| = 0.5 = mu n
  EXPECT_NEAR(pc.margin(x), 0.0, 1e-15);
  FrictionCone sl(ContactModel::soft_linear, 0.5, 0.25);
  VecX y(4);
  y << 0.3, 0.4, 2.0, 0.25;  // ||t||/mu + |tau|/mu_t = 1 + 1 = n
  EXPECT_NEAR(sl.margin(y), 0.0, 1e-15);
  EXPECT_TRUE(sl.contains(y, 1e-12));
  EXPECT_NEAR(sl.weighted_tangential(y), 2.0, 1e-15);
}
