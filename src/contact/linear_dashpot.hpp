// Linear viscous normal force (paper eq. 2).
//
//   f_dis = -eta v_ij Theta(sigma_ij - r_ij) n_ij,   v_ij = (v_i - v_j) . n_ij
//
// v_ij is the *full* relative normal velocity (peculiar plus streaming, see
// integrate/contact_forces.hpp); v_ij < 0 while the grains approach, so the force then pushes
// them apart. The returned magnitude is along n_ij. Units: eta in sqrt(m k).
// For two grains of mass m the pair is a damped oscillator with reduced mass m/2, giving the
// restitution coefficient e = exp(-pi eta / sqrt(2 m k - eta^2)) = exp(-pi) at m = k = eta = 1.
#pragma once

#include "contact/contact_record.hpp"

namespace granrheo::contact {

struct LinearDashpot {
  double eta = 1.0;

  double force(const ContactRecord& c) const { return -eta * c.normal_velocity; }
  // -dF/d(normal velocity) = eta for every contact: it pairs with a spring of mode weight 1.
  double damping_scale() const { return eta; }
};

}  // namespace granrheo::contact
