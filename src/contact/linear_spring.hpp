// Linear elastic normal force (paper eq. 1).
//
//   f_el = k (sigma_ij - r_ij) Theta(sigma_ij - r_ij) n_ij
//
// The returned magnitude is along n_ij = r_ij / |r_ij| with r_ij = r_i - r_j, i.e. positive =
// repulsive, pushing i away from j. Units: force in k sigma_0; energy in k sigma_0^2.
#pragma once

#include "contact/contact_record.hpp"

namespace granrheo::contact {

struct LinearSpring {
  double k = 1.0;

  double force(const ContactRecord& c) const { return k * c.overlap; }
  double energy(const ContactRecord& c) const { return 0.5 * k * c.overlap * c.overlap; }
  // dF/d(overlap) = k: the same for every contact (mode weight 1).
  double stiffness_scale() const { return k; }
  static double mode_weight(const ContactRecord& /*c*/) { return 1.0; }
};

}  // namespace granrheo::contact
