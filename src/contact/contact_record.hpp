// What a contact law sees of one contact, and the normal force it returns.
//
// The pair loop (integrate/contact_forces.hpp) fills one record per contact and hands it to the
// law, which owns its formula and the split of its force into the elastic and dissipative parts
// of the stress (paper eq. 7). The loop is written once for every law (HOOMD-style evaluators).
#pragma once

namespace granrheo::contact {

struct ContactRecord {
  double overlap = 0.0;   // sigma_ij - |r_ij|, > 0 in contact (sigma_ij = R_i + R_j)
  double distance = 0.0;  // |r_ij|
  double radius_i = 0.0;
  double radius_j = 0.0;
  // The full relative normal velocity (v_i - v_j + gamma_dot r_ij,y e_x) . n_ij, peculiar plus
  // streaming; < 0 while the grains approach. Zero for a law evaluated at rest (FIRE).
  double normal_velocity = 0.0;

  // R* = R_i R_j / (R_i + R_j), the radius of curvature of a Hertzian contact.
  double effective_radius() const { return radius_i * radius_j / (radius_i + radius_j); }
};

// Normal force magnitudes along n_ij = r_ij / |r_ij| (positive = repulsive).
struct NormalForce {
  double elastic = 0.0;
  double dissipative = 0.0;
};

// How a law's stiffness and damping scale with the contact, for the stability check
// (integrate/stability.hpp): each contact's stiffness dF/d(overlap) is `stiffness * w` and its
// damping coefficient -dF/d(normal velocity) is `damping * w`, with the same weight w >= 0
// (NormalContact::mode_weight), so that stiffness and damping share their eigenvectors.
struct ModeScale {
  double stiffness = 0.0;
  double damping = 0.0;
};

}  // namespace granrheo::contact
