#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>

#include "../src/grasp_rank.hpp"  // (private: the analyses' rank, checked against the SVD below)
#include "grasplmi/grasp.hpp"

using namespace grasplmi;

namespace {
Contact contact(ContactModel m, Vec3 p, Vec3 n, double mu = 0.5, double mu_t = 0.3) {
  Contact c;
  c.model = m;
  c.position = p;
  c.frame = frame_from_normal(n);
  c.mu = mu;
  c.mu_torsion = mu_t;
  return c;
}

Contact sphere(ContactModel m, double u, double v, double mu = 0, double mu_t = 0) {
  Contact c;
  c.model = m;
  const SpherePoint s = sphere_contact(1.0, u, v);
  c.position = s.position;
  c.frame = s.frame;
  c.mu = mu;
  c.mu_torsion = mu_t;
  return c;
}

std::vector<Contact> paper_ball() {
  return {sphere(ContactModel::frictionless, 0, 0), sphere(ContactModel::frictionless, M_PI / 5, M_PI / 2),
          sphere(ContactModel::soft_elliptic, 0, 2 * M_PI / 3, 0.632, 0.669),
          sphere(ContactModel::point_friction, 0, -2 * M_PI / 3, 0.4)};
}

MatX paper_null_vectors() {
  MatX V(9, 3);
  V.col(0) << 0.1866, 0.6042, 0.1183, -0.2781, -0.5772, 0.2051, 0.2368, 0.2781, -0.0128;
  V.col(1) << 0.7033, -0.3277, -0.0642, -0.3986, 0.1661, -0.1112, -0.1284, 0.3986, -0.1400;
  V.col(2) << 0.3703, 0.3180, 0.0623, 0.1176, 0.4254, 0.1079, 0.1246, -0.1176, 0.7225;
  return V;
}

/// Largest principal angle between the column spans of A and B.
/// sigma_min / sigma_max of G (6 x m).
double rank_ratio(const MatX& G) {
  const VecX s = Eigen::JacobiSVD<MatX>(G).singularValues();
  return s[s.size() - 1] / s[0];
}

double largest_principal_angle(const MatX& A, const MatX& B) {
  const MatX qa = Eigen::JacobiSVD<MatX>(A, Eigen::ComputeThinU).matrixU();
  const MatX qb = Eigen::JacobiSVD<MatX>(B, Eigen::ComputeThinU).matrixU();
  const VecX c = Eigen::JacobiSVD<MatX>(qa.transpose() * qb).singularValues();
  return std::acos(std::min(1.0, c.minCoeff()));
}
}  // namespace

// A contact on top of a unit sphere pushing down: n = -z, t1 = x, t2 = -y.
TEST(GraspMap, OneContactOfEachModelByHand) {
  const Vec3 p(0, 0, 1), n(0, 0, -1);
  MatX fpc(6, 1);
  fpc << 0, 0, -1, 0, 0, 0;
  EXPECT_LT((grasp_map({contact(ContactModel::frictionless, p, n)}) - fpc).norm(), 1e-15);

  MatX pcwf(6, 3);
  pcwf << 1, 0, 0,  //
      0, -1, 0,     //
      0, 0, -1,     //
      0, 1, 0,      // p x t1 = (0,0,1) x (1,0,0) = (0,1,0)
      1, 0, 0,      // p x t2 = (0,0,1) x (0,-1,0) = (1,0,0)
      0, 0, 0;      // p x n = 0
  EXPECT_LT((grasp_map({contact(ContactModel::point_friction, p, n)}) - pcwf).norm(), 1e-15);

  MatX sfc(6, 4);
  sfc.leftCols(3) = pcwf;
  sfc.col(3) << 0, 0, 0, 0, 0, -1;  // torsion about n
  EXPECT_LT((grasp_map({contact(ContactModel::soft_elliptic, p, n)}) - sfc).norm(), 1e-15);
  EXPECT_LT((grasp_map({contact(ContactModel::soft_linear, p, n)}) - sfc).norm(), 1e-15);
}

TEST(GraspMap, AntipodalPointContactsMissTorsionAboutTheirAxis) {
  const auto G = grasp_map({contact(ContactModel::point_friction, Vec3(1, 0, 0), Vec3(-1, 0, 0)),
                            contact(ContactModel::point_friction, Vec3(-1, 0, 0), Vec3(1, 0, 0))});
  const GraspMapAnalysis a = analyze_grasp_map(G, true);
  EXPECT_EQ(a.rank, 5);
  ASSERT_EQ(a.range_complement.cols(), 1);
  EXPECT_NEAR(std::abs(a.range_complement(3, 0)), 1.0, 1e-12);  // moment about x
  ASSERT_EQ(a.null_space.cols(), 1);
  EXPECT_LT((G * a.null_space).norm(), 1e-12);
  // The null space is the squeeze: equal and opposite normal forces.
  VecX squeeze(6);
  squeeze << 0, 0, 1, 0, 0, 1;
  EXPECT_NEAR(std::abs(a.null_space.col(0).dot(squeeze.normalized())), 1.0, 1e-12);
  // Soft contacts add the missing torsion.
  const auto Gs = grasp_map({contact(ContactModel::soft_elliptic, Vec3(1, 0, 0), Vec3(-1, 0, 0)),
                             contact(ContactModel::soft_elliptic, Vec3(-1, 0, 0), Vec3(1, 0, 0))});
  EXPECT_EQ(analyze_grasp_map(Gs).rank, 6);
}

TEST(GraspMap, SingularVectorsRebuildTheMapAndGiveTheLeastNormForce) {
  // Rank 5 (antipodal point contacts), 6 (three contacts) and fewer
  // components than rows (one contact): both of the analysis' routes.
  const std::vector<std::vector<Contact>> grasps = {
      {contact(ContactModel::point_friction, Vec3(1, 0, 0), Vec3(-1, 0, 0)),
       contact(ContactModel::point_friction, Vec3(-1, 0, 0), Vec3(1, 0, 0))},
      paper_ball(),
      {contact(ContactModel::soft_elliptic, Vec3(0, 1, 0), Vec3(0, -1, 0))}};
  for (const auto& contacts : grasps) {
    const MatX G = grasp_map(contacts);
    const GraspMapAnalysis a = analyze_grasp_map(G);
    const Eigen::JacobiSVD<MatX> svd(G);
    ASSERT_EQ(a.singular_values.size(), svd.singularValues().size());
    EXPECT_LT((a.singular_values - svd.singularValues()).norm(), 1e-12);
    ASSERT_EQ(a.range.cols(), a.rank);
    ASSERT_EQ(a.row_space.cols(), a.rank);
    EXPECT_LT((a.range * a.singular_values.head(a.rank).asDiagonal() * a.row_space.transpose() - G).norm(), 1e-12);
    EXPECT_LT((a.row_space.transpose() * a.row_space - MatX::Identity(a.rank, a.rank)).norm(), 1e-12);
    MatX basis(6, 6);
    basis << a.range, a.range_complement;
    EXPECT_LT((basis.transpose() * basis - MatX::Identity(6, 6)).norm(), 1e-12);
    Vec6 F;
    F << 0.3, -1, 2, 0.1, 0.4, -0.2;
    EXPECT_LT((a.least_norm_force(F) - pseudo_inverse(G) * F).norm(), 1e-12);
  }
}

TEST(GraspMap, AnalysesRankIsTheSvdsAndItsBoundProvesOnlyWhatHolds) {
  // Well conditioned (the paper's ball), rank 5 (antipodal point contacts),
  // a sixth singular value just above and just below the rank tolerance
  // (the paper's ball with one row of G shrunk), and fewer components than
  // rows: the rank must be the SVD's in every case, the bound's shortcut
  // taken only where the smallest singular value is well clear of it.
  const MatX paper = grasp_map(paper_ball());
  const Eigen::JacobiSVD<MatX> paper_svd(paper, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const auto shrunk = [&](double ratio) {  // the sixth singular value at ratio times the first
    VecX s = paper_svd.singularValues();
    s[5] = ratio * s[0];
    return MatX(paper_svd.matrixU() * s.asDiagonal() * paper_svd.matrixV().leftCols(6).transpose());
  };
  const std::vector<MatX> maps = {
      paper,
      grasp_map({contact(ContactModel::point_friction, Vec3(1, 0, 0), Vec3(-1, 0, 0)),
                 contact(ContactModel::point_friction, Vec3(-1, 0, 0), Vec3(1, 0, 0))}),
      shrunk(3 * kRankTolerance), shrunk(0.3 * kRankTolerance), shrunk(1e-3),
      grasp_map({contact(ContactModel::soft_elliptic, Vec3(0, 1, 0), Vec3(0, -1, 0))})};
  const std::vector<int> ranks = {6, 5, 6, 5, 6, 4};
  const std::vector<bool> by_bound = {true, false, false, false, true, false};
  Vec6 F;
  F << 0.3, -1, 2, 0.1, 0.4, -0.2;
  detail::GraspMapRank rank;  // (one, reused as the analyses reuse theirs)
  for (size_t i = 0; i < maps.size(); ++i) {
    SCOPED_TRACE(i);
    const GraspMapAnalysis a = analyze_grasp_map(maps[i]);
    rank.analyze(maps[i], true);
    EXPECT_EQ(a.rank, ranks[i]);
    EXPECT_EQ(rank.rank(), ranks[i]);
    EXPECT_EQ(rank.certified_by_bound(), by_bound[i]);
    ASSERT_EQ(rank.range_complement().cols(), 6 - ranks[i]);
    const MatX N = rank.null_space(maps[i]), N_svd = analyze_grasp_map(maps[i], true).null_space;
    ASSERT_EQ(N.cols(), N_svd.cols());  // (the same null space, up to its basis)
    EXPECT_LT((N * N.transpose() - N_svd * N_svd.transpose()).norm(), 1e-12 / rank_ratio(maps[i]));
    if (ranks[i] < 6) {  // (the same complement as the SVD's, up to its basis)
      EXPECT_LT((rank.range_complement() * rank.range_complement().transpose() -
                 a.range_complement * a.range_complement.transpose()).norm(), 1e-12);
    } else {
      const VecX x = rank.least_norm_force(F);
      EXPECT_LT((maps[i] * x - F).norm(), 1e-9 * F.norm() / rank_ratio(maps[i]));
      EXPECT_LT((x - a.least_norm_force(F)).norm(), 1e-9 * x.norm() / rank_ratio(maps[i]));
    }
  }
}

TEST(GraspMap, PaperExampleRankAndPrintedNullSpace) {
  const MatX G = grasp_map(paper_ball());
  ASSERT_EQ(G.cols(), 9);
  const GraspMapAnalysis a = analyze_grasp_map(G, true);
  EXPECT_EQ(a.rank, 6);
  ASSERT_EQ(a.null_space.cols(), 3);
  EXPECT_LT((G * a.null_space).norm(), 1e-12);
  EXPECT_LT((a.null_space.transpose() * a.null_space - MatX::Identity(3, 3)).norm(), 1e-12);
  const MatX printed = paper_null_vectors();
  EXPECT_LT(largest_principal_angle(printed, a.null_space), 1e-3);
  for (int j = 0; j < 3; ++j) EXPECT_LT((G * printed.col(j)).norm(), 1e-3);
  // The printed vectors are the trailing columns of the Householder QR of G'
  // up to sign.
  for (int j = 0; j < 3; ++j)
    EXPECT_LT(std::min((a.null_space.col(j) - printed.col(j)).norm(), (a.null_space.col(j) + printed.col(j)).norm()), 1e-3);
}

TEST(Parametrization, AdmissibleSubspaceAndInternalBasis) {
  const auto contacts = paper_ball();
  const MatX G = grasp_map(contacts);
  Vec6 F;
  F << 2.1, -0.2, -4.3, 0.4, -1.5, 0.6;
  const ForceParametrization all = admissible_parametrization(G, F, std::nullopt);
  EXPECT_LT(all.residual, 1e-12);
  EXPECT_EQ(all.V.cols(), 3);
  EXPECT_LT((G * all.V).norm(), 1e-12);
  EXPECT_LT((all.x0 - pseudo_inverse(G) * F).norm(), 1e-12);  // G# F when all is admissible

  // An admissible basis that misses one null direction leaves two free ones,
  // and every parametrized force lies in the admissible range.
  const GraspMapAnalysis a = analyze_grasp_map(G, true);
  MatX J(9, 8);
  J << pseudo_inverse(G) * MatX::Identity(6, 6), a.null_space.rightCols(2);
  const ForceParametrization part = admissible_parametrization(G, F, J);
  EXPECT_EQ(part.V.cols(), 2);
  EXPECT_LT(part.residual, 1e-12);
  VecX z(2);
  z << 0.7, -1.3;
  const VecX x = part.force(z);
  EXPECT_LT((G * x - F).norm(), 1e-12);
  const VecX coef = J.colPivHouseholderQr().solve(x);
  EXPECT_LT((J * coef - x).norm(), 1e-10);

  const ForceParametrization ib = internal_basis_parametrization(G, F, paper_null_vectors().rightCols(2));
  EXPECT_EQ(ib.V.cols(), 2);
  EXPECT_TRUE(ib.V == paper_null_vectors().rightCols(2));  // used exactly as given
  const double res = (G * ib.force(z) - F).cwiseAbs().maxCoeff();
  EXPECT_GT(res, 1e-6);  // the rounded basis leaves a small residual
  EXPECT_LT(res, 5e-3);
}

TEST(EffortLmi, SlacksOfLimitsAndBounds) {
  Hand h;
  h.jacobian = MatX::Zero(3, 2);
  h.jacobian << 1, 0, 0, 2, 1, 1;
  h.tau_min = Eigen::Vector2d(-1, -std::numeric_limits<double>::infinity());
  h.tau_max = Eigen::Vector2d(1, 3);
  h.tau_ext = Eigen::Vector2d(0.5, -0.5);
  ForceBounds b{VecX::Constant(3, -10), VecX::Constant(3, 10)};
  b.upper[1] = std::numeric_limits<double>::infinity();
  const LinearSlacks s = effort_slacks(3, &h, &b);
  EXPECT_EQ(s.size(), 1 + 2 + 3 + 2);
  VecX x(3);
  x << 0.2, -0.4, 1.0;
  const VecX tau = h.joint_efforts(x);  // (1.7, -0.3)
  VecX expected(8);
  expected << tau[0] + 1, 1 - tau[0], 3 - tau[1], x[0] + 10, x[1] + 10, x[2] + 10, 10 - x[0], 10 - x[2];
  EXPECT_LT((s.evaluate(x) - expected).norm(), 1e-14);
  // D(x) = blockdiag(P(x), T(x)).
  std::vector<Contact> one{contact(ContactModel::point_friction, Vec3(0, 0, 1), Vec3(0, 0, -1))};
  const MatX D = grasp_lmi(one, s, x);
  EXPECT_EQ(D.rows(), 3 + 8);
  EXPECT_LT((D.topLeftCorner(3, 3) - FrictionCone(one[0]).lmi_block(x)).norm(), 1e-15);
  EXPECT_LT((D.bottomRightCorner(8, 8) - MatX(expected.asDiagonal())).norm(), 1e-15);
  EXPECT_EQ(D.block(0, 3, 3, 8).norm(), 0.0);
}
