#include "grasplmi/contact.hpp"
#include "grasp_columns.hpp"

#include <cmath>
#include <stdexcept>

namespace grasplmi {

std::string_view to_string(ContactModel model) {
  switch (model) {
    case ContactModel::frictionless: return "frictionless";
    case ContactModel::point_friction: return "point_friction";
    case ContactModel::soft_elliptic: return "soft_elliptic";
    case ContactModel::soft_linear: return "soft_linear";
  }
  return "unknown";
}

std::optional<ContactModel> contact_model_from_string(std::string_view name) {
  for (auto m : {ContactModel::frictionless, ContactModel::point_friction, ContactModel::soft_elliptic,
                 ContactModel::soft_linear})
    if (to_string(m) == name) return m;
  return std::nullopt;
}

int wrench_size(ContactModel model) {
  switch (model) {
    case ContactModel::frictionless: return 1;
    case ContactModel::point_friction: return 3;
    default: return 4;
  }
}

int lmi_block_size(ContactModel model) {
  switch (model) {
    case ContactModel::frictionless: return 1;
    case ContactModel::point_friction: return 3;
    case ContactModel::soft_elliptic: return 4;
    case ContactModel::soft_linear: return 7;
  }
  return 0;
}

int normal_index(ContactModel model) { return model == ContactModel::frictionless ? 0 : 2; }

bool has_torsion(ContactModel model) {
  return model == ContactModel::soft_elliptic || model == ContactModel::soft_linear;
}

Mat3 ContactFrame::rotation() const {
  Mat3 r;
  r.col(0) = t1;
  r.col(1) = t2;
  r.col(2) = n;
  return r;
}

ContactFrame frame_from_normal(const Vec3& normal, const std::optional<Vec3>& tangent) {
  const double len = normal.norm();
  if (!(len > 1e-12)) throw std::invalid_argument("must be a nonzero vector");
  ContactFrame f;
  f.n = normal / len;
  Vec3 hint;
  if (tangent) {
    hint = *tangent;
  } else {
    // The axis least aligned with n projects with the largest norm; strict
    // comparison keeps x before y before z on ties.
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(f.n[k]) < std::abs(f.n[axis])) axis = k;
    hint = Vec3::Unit(axis);
  }
  Vec3 t1 = hint - hint.dot(f.n) * f.n;
  const double tl = t1.norm();
  if (!(tl > 1e-9 * std::max(1.0, hint.norm()))) throw std::invalid_argument("tangent is parallel to the normal");
  f.t1 = t1 / tl;
  f.t2 = f.n.cross(f.t1);
  return f;
}

SpherePoint sphere_contact(double radius, double u, double v) {
  const double cu = std::cos(u), su = std::sin(u), cv = std::cos(v), sv = std::sin(v);
  SpherePoint s;
  s.position = radius * Vec3(cu * cv, cu * sv, su);
  s.frame.t1 = Vec3(-su * cv, -su * sv, cu);  // d/du, already unit length
  const Vec3 dv(-cu * sv, cu * cv, 0.0);
  // |d/dv| = |cos u|; at a pole take the limit of the normalized derivative.
  s.frame.t2 = std::abs(cu) > 1e-12 ? Vec3(dv / dv.norm()) : Vec3(-sv, cv, 0.0);
  s.frame.n = s.frame.t1.cross(s.frame.t2);
  return s;
}

MatX wrench_basis(ContactModel model) {
  MatX b = MatX::Zero(6, wrench_size(model));
  switch (model) {
    case ContactModel::frictionless: b(2, 0) = 1; break;
    case ContactModel::point_friction: b.topRows(3).setIdentity(); break;
    case ContactModel::soft_elliptic:
    case ContactModel::soft_linear:
      b.topLeftCorner(3, 3).setIdentity();
      b(5, 3) = 1;
      break;
  }
  return b;
}

namespace detail {
void write_contact_grasp_map(const Contact& c, Eigen::Ref<MatX> out) {
  // The contact's columns of the adjoint [R 0; p^ R R]: the wrench basis
  // only picks columns (force t1 t2 n, then the moment about n), so they
  // are written straight into G.
  const Mat3 r = c.frame.rotation();
  const auto force_column = [&](int j, int into) {
    out.col(into).head<3>() = r.col(j);
    out.col(into).tail<3>() = c.position.cross(r.col(j));
  };
  switch (c.model) {
    case ContactModel::frictionless: force_column(2, 0); break;
    case ContactModel::point_friction:
      for (int j = 0; j < 3; ++j) force_column(j, j);
      break;
    case ContactModel::soft_elliptic:
    case ContactModel::soft_linear:
      for (int j = 0; j < 3; ++j) force_column(j, j);
      out.col(3).head<3>().setZero();
      out.col(3).tail<3>() = r.col(2);
      break;
  }
}
}  // namespace detail

MatX contact_grasp_map(const Contact& c) {
  MatX g(6, c.size());
  detail::write_contact_grasp_map(c, g);
  return g;
}

}  // namespace grasplmi
