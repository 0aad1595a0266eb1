// Hertzian elastic normal force of two spheres (Hertz 1882; Johnson, Contact Mechanics, 1985,
// ch. 4), in LAMMPS's gran/hertz form with the spring constant k = (4/3) E*:
//
//   f_el = k sqrt(R* delta) delta,   R* = R_i R_j / (R_i + R_j),   delta = sigma_ij - r_ij
//
// U = (2/5) k sqrt(R*) delta^(5/2) (so that f_el = dU/d delta), and the contact stiffness
// df_el/d delta = (3/2) k sqrt(R* delta) grows with the overlap. The same formula is used for
// disks in 2D (as LAMMPS does), where it is a model, not Hertz's solution. Units: k in force per
// sigma_0^2 (F = k sigma_0^(1/2) delta^(3/2) has the dimension of a force), energy in force
// times sigma_0.
#pragma once

#include <cmath>

#include "contact/contact_record.hpp"

namespace granrheo::contact {

struct HertzSpring {
  double k = 1.0;

  // sqrt(R* delta): the factor that the spring and its matching dashpot share.
  static double contact_factor(const ContactRecord& c) {
    return std::sqrt(c.effective_radius() * c.overlap);
  }
  double force(const ContactRecord& c) const { return k * contact_factor(c) * c.overlap; }
  double energy(const ContactRecord& c) const {
    return 0.4 * k * contact_factor(c) * c.overlap * c.overlap;
  }
  // df_el/d delta = (3/2) k sqrt(R* delta): scale (3/2) k, weight sqrt(R* delta).
  double stiffness_scale() const { return 1.5 * k; }
  static double mode_weight(const ContactRecord& c) { return contact_factor(c); }
};

}  // namespace granrheo::contact
