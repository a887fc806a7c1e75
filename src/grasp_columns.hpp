#pragma once
// The grasp map written into storage the caller keeps (a formulation's,
// a trajectory's), so that forming G for every problem of a run allocates
// nothing: what contact_grasp_map and grasp_map return, column for column.
#include "grasplmi/contact.hpp"

namespace grasplmi::detail {

/// The contact's 6 x size() block of G into `out`.
void write_contact_grasp_map(const Contact& contact, Eigen::Ref<MatX> out);

/// G (6 x m) for contacts whose wrench offsets are `offsets` (k + 1
/// entries), resized only where m changed.
inline void write_grasp_map(const std::vector<Contact>& contacts, const std::vector<int>& offsets, MatX& G) {
  G.resize(6, offsets.back());
  for (size_t i = 0; i < contacts.size(); ++i)
    write_contact_grasp_map(contacts[i], G.middleCols(offsets[i], offsets[i + 1] - offsets[i]));
}

}  // namespace grasplmi::detail
