// Reference contact-force kernel: a plain O(N^2) loop over all pairs, the oracle for the
// optimised path (OpenMM's "reference platform" idea).
//
// It is written for reading, not for speed: no neighbor list, no cell list, no stored image
// codes, no branch-free tricks. Every pair i != j is visited, its separation is the minimum
// image of the raw positions, and the contact law is applied with the textbook formulas. Tests
// compare compute_contact_forces (integrate/contact_forces.hpp, Verlet list + image table)
// against it: a pair missing from the list, a wrong image shift or a wrong streaming term shows
// up as a force difference. Never use it in a production run (it costs N^2 minimum images).
//
// For each ordered pair (i, j), i != j, with peculiar velocities v (paper eqs. 3-4):
//   r_ij     = boundary.minimum_image(r_i - r_j)        (Lees-Edwards minimum image)
//   |r_ij|   = sqrt(r_ij . r_ij),  n_ij = r_ij / |r_ij|
//   sigma_ij = R_i + R_j,  overlap = sigma_ij - |r_ij|, in contact iff |r_ij| < sigma_ij
//   v_ij     = [(v_i - v_j) + gamma_dot r_ij,y e_x] . n_ij  (full relative normal velocity: the
//              streaming velocity gamma_dot y e_x differs by gamma_dot r_ij,y between i and j;
//              across the boundary r_ij,y contains the period L_y, which is the image's
//              velocity shift gamma_dot L_y)
//   f_el     = law's elastic part (k overlap for the linear law, paper eq. 1; positive =
//              repulsive)
//   f_dis    = law's damping part (-eta v_ij for the linear law, paper eq. 2)
//   force on i += (f_el + f_dis) n_ij,  acceleration_i = force_i / m
// and, when `observables` is given, the sums of paper eq. (7) over the pairs, each once (i < j),
// as its one contact part:
//   elastic_xy   += r_ij,x f_el n_ij,y              dissipative_xy += r_ij,x f_dis n_ij,y
//   virial_trace += (f_el + f_dis) |r_ij|           elastic_energy += U(overlap)
//   dissipation  -= f_dis v_ij  (= eta v_ij^2)
//   max_overlap_ratio = max overlap / min(2R)       contacts += 1
// The kinetic parts of `observables` are not touched (the integrator fills them).
//
// The minimum image returned by LeesEdwards::minimum_image is the shortest image whenever
// |r_ij| < min(L) / 2; the box check below guarantees that for every pair in contact, so each
// contact is found exactly once from each side.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "contact/normal_contact.hpp"
#include "core/particles.hpp"
#include "core/vec.hpp"
#include "integrate/contact_forces.hpp"
#include "space/lees_edwards.hpp"

namespace granrheo {

template <int D, class Law>
void reference_contact_forces(const Particles<D>& particles, ConstArrays<D> velocity,
                              const LeesEdwards<D>& boundary, double strain_rate, const Law& law,
                              MutableArrays<D> acceleration, StepObservables* observables) {
  const std::size_t n = particles.size();
  const double max_contact_distance = 2.0 * particles.max_radius();
  for (int d = 0; d < D; ++d) {
    if (boundary.box().length[d] <= 2.0 * max_contact_distance) {
      throw std::invalid_argument(
          "reference_contact_forces: a box edge is not longer than twice the largest contact "
          "distance, so a pair could touch through two images");
    }
  }
  ContactSums sums;
  for (std::size_t i = 0; i < n; ++i) {
    Vec<D> force{};
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      Vec<D> raw;
      for (int d = 0; d < D; ++d) raw[d] = particles.position[d][i] - particles.position[d][j];
      const Vec<D> r = boundary.minimum_image(raw);
      const double distance = norm<D>(r);
      const double contact_distance = particles.radius[i] + particles.radius[j];
      if (!(distance < contact_distance)) continue;  // Theta(sigma_ij - r_ij)

      Vec<D> normal;
      for (int d = 0; d < D; ++d) normal[d] = r[d] / distance;
      // Full relative velocity: peculiar difference plus streaming difference gamma_dot r_y e_x.
      Vec<D> relative_velocity;
      for (int d = 0; d < D; ++d) relative_velocity[d] = velocity[d][i] - velocity[d][j];
      relative_velocity[0] += strain_rate * r[1];
      const double normal_velocity = dot<D>(relative_velocity, normal);

      const double overlap = contact_distance - distance;
      const contact::ContactRecord record{overlap, distance, particles.radius[i],
                                          particles.radius[j], normal_velocity};
      const contact::NormalForce f = law.evaluate(record);  // the law's formula (eqs. 1-2)
      for (int d = 0; d < D; ++d) force[d] += (f.elastic + f.dissipative) * normal[d];

      if (j > i) {
        // paper eq. (7): r_ij,x f_ij,y, each pair once
        sums.elastic_xy += r[0] * f.elastic * normal[1];
        sums.dissipative_xy += r[0] * f.dissipative * normal[1];
        sums.virial_trace += (f.elastic + f.dissipative) * distance;
        sums.elastic_energy += law.energy(record);
        sums.dissipation -= f.dissipative * normal_velocity;
        const double smaller_diameter = 2.0 * std::min(particles.radius[i], particles.radius[j]);
        sums.max_overlap_ratio = std::max(sums.max_overlap_ratio, overlap / smaller_diameter);
        ++sums.contacts;
      }
    }
    for (int d = 0; d < D; ++d) acceleration[d][i] = force[d] / particles.mass;
  }
  if (observables != nullptr) observables->contact_parts.assign(1, sums);
}

}  // namespace granrheo
