#include "grasplmi/friction_cone.hpp"

#include <array>
#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <limits>

namespace grasplmi {

double arrow_margin(const Eigen::Ref<const VecX>& w) {
  if (w.size() == 1) return w[0];
  return w[0] - w.tail(w.size() - 1).norm();
}

double arrow_log_det(const Eigen::Ref<const VecX>& w) {
  const double a = w[0];
  if (!(a > 0)) return -std::numeric_limits<double>::infinity();
  if (w.size() == 1) return std::log(a);
  const double u2 = w.tail(w.size() - 1).squaredNorm();
  const double q = static_cast<double>(w.size());
  if (!(a * a > u2)) return -std::numeric_limits<double>::infinity();
  return (q - 2) * std::log(a) + std::log(a * a - u2);
}

MatX arrow_matrix(const Eigen::Ref<const VecX>& w) {
  const int q = static_cast<int>(w.size());
  MatX a = w[0] * MatX::Identity(q, q);
  if (q > 1) {
    a.block(0, q - 1, q - 1, 1) = w.tail(q - 1);
    a.block(q - 1, 0, 1, q - 1) = w.tail(q - 1).transpose();
  }
  return a;
}

int FrictionCone::piece_count() const {
  switch (model) {
    case ContactModel::frictionless:
    case ContactModel::point_friction:
    case ContactModel::soft_elliptic: return 1;
    case ContactModel::soft_linear: return 3;
  }
  return 0;
}

ConePiece::Kind FrictionCone::piece_kind(int j) const {
  const bool scalar = model == ContactModel::frictionless || (model == ContactModel::soft_linear && j == 0);
  return scalar ? ConePiece::Kind::scalar : ConePiece::Kind::arrow;
}

int FrictionCone::piece_size(int j) const {
  switch (model) {
    case ContactModel::frictionless: return 1;
    case ContactModel::point_friction: return 3;
    case ContactModel::soft_elliptic: return 4;
    case ContactModel::soft_linear: return j == 0 ? 1 : 3;
  }
  return 0;
}

void FrictionCone::piece_map(int j, Eigen::Ref<MatX> m) const {
  m.setZero();
  switch (model) {
    case ContactModel::frictionless: m(0, 0) = 1; break;
    case ContactModel::point_friction:
      m(0, 2) = mu;  // a = mu n
      m(1, 0) = 1;   // u = (t1, t2)
      m(2, 1) = 1;
      break;
    case ContactModel::soft_elliptic:
      m(0, 2) = 1;               // a = n
      m(1, 0) = 1.0 / mu;        // u = (t1/mu, t2/mu, tau/mu_t)
      m(2, 1) = 1.0 / mu;
      m(3, 3) = 1.0 / mu_torsion;
      break;
    case ContactModel::soft_linear:
      if (j == 0) {  // [n]
        m(0, 2) = 1;
      } else {  // d = mu (n + tau/mu_t), then s = mu (n - tau/mu_t)
        const double sign = j == 1 ? 1.0 : -1.0;
        m(0, 2) = mu;
        m(0, 3) = sign * mu / mu_torsion;
        m(1, 0) = 1;
        m(2, 1) = 1;
      }
      break;
  }
}

void FrictionCone::piece_map_derivative(int j, bool torsion, Eigen::Ref<MatX> m) const {
  m.setZero();
  switch (model) {
    case ContactModel::frictionless: break;
    case ContactModel::point_friction:
      if (!torsion) m(0, 2) = 1;
      break;
    case ContactModel::soft_elliptic:
      if (torsion) {
        m(3, 3) = -1.0 / (mu_torsion * mu_torsion);
      } else {
        m(1, 0) = m(2, 1) = -1.0 / (mu * mu);
      }
      break;
    case ContactModel::soft_linear:
      if (j == 0) break;
      {
        const double sign = j == 1 ? 1.0 : -1.0;
        if (torsion) {
          m(0, 3) = -sign * mu / (mu_torsion * mu_torsion);
        } else {
          m(0, 2) = 1;
          m(0, 3) = sign / mu_torsion;
        }
      }
      break;
  }
}

std::vector<ConePiece> FrictionCone::pieces() const {
  std::vector<ConePiece> out;
  for (int j = 0; j < piece_count(); ++j) {
    ConePiece piece{piece_kind(j), MatX(piece_size(j), wrench_size())};
    piece_map(j, piece.map);
    out.push_back(std::move(piece));
  }
  return out;
}

namespace {
/// Every piece's w = map * x_i, formed on the stack in the maps' own
/// arithmetic (margins and log dets are taken per contact of every answer
/// checked, where building the maps would cost more than the check).
struct PieceValues {
  int count = 0;
  std::array<Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1>, 3> w;
};
PieceValues piece_values(const FrictionCone& c, const Eigen::Ref<const VecX>& x) {
  PieceValues v;
  auto put = [&v](std::initializer_list<double> w) {
    auto& out = v.w[v.count++];
    out.resize(static_cast<Eigen::Index>(w.size()));
    Eigen::Index a = 0;
    for (double e : w) out[a++] = e;
  };
  switch (c.model) {
    case ContactModel::frictionless: put({x[0]}); break;
    case ContactModel::point_friction: put({c.mu * x[2], x[0], x[1]}); break;
    case ContactModel::soft_elliptic:
      put({x[2], (1.0 / c.mu) * x[0], (1.0 / c.mu) * x[1], (1.0 / c.mu_torsion) * x[3]});
      break;
    case ContactModel::soft_linear:
      put({x[2]});
      for (double sign : {1.0, -1.0}) put({c.mu * x[2] + (sign * c.mu / c.mu_torsion) * x[3], x[0], x[1]});
      break;
  }
  return v;
}
}  // namespace

bool FrictionCone::contains(const Eigen::Ref<const VecX>& x, double tol) const {
  switch (model) {
    case ContactModel::frictionless: return x[0] >= -tol;
    case ContactModel::point_friction: return std::hypot(x[0], x[1]) <= mu * x[2] + tol;
    case ContactModel::soft_elliptic: {
      const double w = std::sqrt((x[0] * x[0] + x[1] * x[1]) / (mu * mu) +
                                 x[3] * x[3] / (mu_torsion * mu_torsion));
      return w <= x[2] + tol;
    }
    case ContactModel::soft_linear:
      return std::hypot(x[0], x[1]) / mu + std::abs(x[3]) / mu_torsion <= x[2] + tol;
  }
  return false;
}

double FrictionCone::weighted_tangential(const Eigen::Ref<const VecX>& x) const {
  switch (model) {
    case ContactModel::frictionless: return 0.0;
    case ContactModel::point_friction: return std::hypot(x[0], x[1]) / mu;
    case ContactModel::soft_elliptic:
      return std::sqrt((x[0] * x[0] + x[1] * x[1]) / (mu * mu) + x[3] * x[3] / (mu_torsion * mu_torsion));
    case ContactModel::soft_linear: return std::hypot(x[0], x[1]) / mu + std::abs(x[3]) / mu_torsion;
  }
  return 0.0;
}

double FrictionCone::margin(const Eigen::Ref<const VecX>& x) const {
  const PieceValues v = piece_values(*this, x);
  double m = std::numeric_limits<double>::infinity();
  for (int j = 0; j < v.count; ++j) m = std::min(m, arrow_margin(v.w[j]));
  return m;
}

double FrictionCone::log_det(const Eigen::Ref<const VecX>& x) const {
  const PieceValues v = piece_values(*this, x);
  double s = 0.0;
  for (int j = 0; j < v.count; ++j) s += arrow_log_det(v.w[j]);
  return s;
}

MatX FrictionCone::lmi_block(const Eigen::Ref<const VecX>& x) const {
  const int q = block_size();
  MatX out = MatX::Zero(q, q);
  int at = 0;
  for (const auto& p : pieces()) {
    out.block(at, at, p.size(), p.size()) = arrow_matrix(p.map * x);
    at += p.size();
  }
  return out;
}

MatX linearized_cone(const Contact& contact, int facets) {
  if (facets < 3) throw std::invalid_argument("linearized_cone: need at least 3 facets, got " + std::to_string(facets));
  if (contact.model == ContactModel::frictionless) return MatX::Ones(1, 1);
  const bool soft = has_torsion(contact.model);
  const bool linear = contact.model == ContactModel::soft_linear;
  const double mu = contact.mu;
  const double apothem = std::cos(M_PI / facets);  // the polygon's inner radius on the unit circle
  // Scale of the tangential part: soft_elliptic's eigenvalue is n - ||(t/mu, tau/mu_t)||,
  // point_friction's and soft_linear's mu n - ||t||.
  const double t_scale = contact.model == ContactModel::soft_elliptic ? 1.0 / (mu * apothem) : 1.0 / apothem;
  const double n_coef = contact.model == ContactModel::soft_elliptic ? 1.0 : mu;
  const double tau_coef = linear ? mu / contact.mu_torsion : 1.0 / contact.mu_torsion;
  const int rows = soft ? 2 * facets : facets;
  MatX L = MatX::Zero(rows + (linear ? 1 : 0), contact.size());
  for (int k = 0; k < facets; ++k) {
    const double phi = 2.0 * M_PI * (k + 0.5) / facets;  // facet k's outward normal in (t1, t2)
    for (int side = 0; side < (soft ? 2 : 1); ++side) {
      auto row = L.row(soft ? 2 * k + side : k);
      row[0] = -std::cos(phi) * t_scale;
      row[1] = -std::sin(phi) * t_scale;
      row[2] = n_coef;
      if (soft) row[3] = side == 0 ? -tau_coef : tau_coef;
    }
  }
  if (linear) L(rows, 2) = 1.0;  // the block's [n], as in the exact LMI
  return L;
}

}  // namespace grasplmi
