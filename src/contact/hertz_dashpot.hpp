// The dashpot that goes with the Hertzian spring (contact/hertz_spring.hpp), LAMMPS gran/hertz's
// normal damping:
//
//   f_dis = -eta sqrt(R* delta) v_ij
//
// Its coefficient grows with the contact's stiffness, sqrt(R* delta), so that damping and
// stiffness keep a fixed ratio on every contact (the stability check relies on it:
// contact/contact_record.hpp, ModeScale). Units: eta in sqrt(m k / sigma_0), with k in
// k sigma_0^-2 of the Hertzian spring.
#pragma once

#include "contact/contact_record.hpp"
#include "contact/hertz_spring.hpp"

namespace granrheo::contact {

struct HertzDashpot {
  double eta = 1.0;

  double force(const ContactRecord& c) const {
    return -eta * HertzSpring::contact_factor(c) * c.normal_velocity;
  }
  double damping_scale() const { return eta; }
};

}  // namespace granrheo::contact
