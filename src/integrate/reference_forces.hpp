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
#include <cstdint>
#include <map>
#include <stdexcept>
#include <utility>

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

// The frictional laws' reference (contact/frictional_contact.hpp), with the kinematics of
// integrate/friction.hpp written out here again by hand. The history is a map from a pair's
// creation ids (lower, upper) to its stretch xi and last separation r, both as vectors from the
// upper id's grain to the lower's. For each pair i < j in contact, with s = +1 when id_i < id_j
// (else -1), a_i = R_i - delta/2, a_j = R_j - delta/2 and n = r_ij / |r_ij|:
//   kept pair:  m = (r_ij + s r) / |.|,  dr = r_ij - s r - dt (a_i w'_i + a_j w'_j) x m
//               xi = s xi_kept + dr - (dr . m) m, turned into the plane normal to n with its
//               length kept                           (w' the half-step spins)
//   new pair:   xi = 0
//   v_c = (v_i - v_j) + gamma_dot r_ij,y e_x - (a_i w_i + a_j w_j) x n,  v_n = v_c . n,
//   v_t = v_c - v_n n, and the law's normal force and tangential force (its slider) from them;
//   force on i += F_n n + F_t, on j -= the same; torque / (c m): i and j -= a n x F_t / (c m)
// and the stretch the law leaves goes into `kept` (as s xi', by ids). 2D spins are z components.
template <int D>
struct ReferenceHistory {
  struct Pair {
    Vec<D> stretch{};
    Vec<D> separation{};
  };
  std::map<std::pair<std::uint32_t, std::uint32_t>, Pair> pairs;
};

template <int D, class Law>
void reference_frictional_forces(const Particles<D>& particles, ConstArrays<D> velocity,
                                 const std::vector<std::array<double, 3>>& spin,
                                 const std::vector<std::array<double, 3>>& half_step_spin,
                                 const LeesEdwards<D>& boundary, double strain_rate, double dt,
                                 const Law& law, const ReferenceHistory<D>& history,
                                 MutableArrays<D> acceleration,
                                 std::vector<std::array<double, 3>>& torque,
                                 ReferenceHistory<D>& kept) {
  const auto cross = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    return std::array<double, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                                 a[0] * b[1] - a[1] * b[0]};
  };
  const auto lift = [](const Vec<D>& v) {
    std::array<double, 3> out{};
    for (int d = 0; d < D; ++d) out[d] = v[d];
    return out;
  };
  const std::size_t n = particles.size();
  torque.assign(n, {0.0, 0.0, 0.0});
  kept.pairs.clear();
  std::vector<Vec<D>> force(n, Vec<D>{});
  const double inverse_inertia_mass = 1.0 / (Particles<D>::kInertiaFactor * particles.mass);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      Vec<D> raw;
      for (int d = 0; d < D; ++d) raw[d] = particles.position[d][i] - particles.position[d][j];
      const Vec<D> r = boundary.minimum_image(raw);
      const double distance = norm<D>(r);
      const double overlap = particles.radius[i] + particles.radius[j] - distance;
      if (!(overlap > 0.0)) continue;
      Vec<D> unit;
      for (int d = 0; d < D; ++d) unit[d] = r[d] / distance;
      const double arm_i = particles.radius[i] - 0.5 * overlap;
      const double arm_j = particles.radius[j] - 0.5 * overlap;
      const bool ordered = particles.id[i] < particles.id[j];
      const double sign = ordered ? 1.0 : -1.0;
      const auto key = ordered ? std::pair{particles.id[i], particles.id[j]}
                               : std::pair{particles.id[j], particles.id[i]};
      Vec<D> stretch{};
      if (const auto found = history.pairs.find(key); found != history.pairs.end()) {
        std::array<double, 3> w{}, mid{};
        double mid_size = 0.0;
        for (int d = 0; d < D; ++d) {
          mid[d] = r[d] + sign * found->second.separation[d];
          mid_size += mid[d] * mid[d];
        }
        for (double& m : mid) m /= std::sqrt(mid_size);
        for (int a = 0; a < 3; ++a)
          w[a] = arm_i * half_step_spin[i][a] + arm_j * half_step_spin[j][a];
        const std::array<double, 3> rolling = cross(w, mid);
        Vec<D> step;
        double along = 0.0;
        for (int d = 0; d < D; ++d) {
          step[d] = r[d] - sign * found->second.separation[d] - dt * rolling[d];
          along += step[d] * mid[d];
        }
        for (int d = 0; d < D; ++d) {
          stretch[d] = sign * found->second.stretch[d] + step[d] - along * mid[d];
        }
        const double length = norm<D>(stretch);
        const double normal_part = dot<D>(stretch, unit);
        for (int d = 0; d < D; ++d) stretch[d] -= normal_part * unit[d];
        const double projected = norm<D>(stretch);
        if (projected > 0.0) {
          for (int d = 0; d < D; ++d) stretch[d] *= length / projected;
        }
      }
      std::array<double, 3> w{};
      for (int a = 0; a < 3; ++a) w[a] = arm_i * spin[i][a] + arm_j * spin[j][a];
      const std::array<double, 3> rolling = cross(w, lift(unit));
      Vec<D> contact_velocity;
      for (int d = 0; d < D; ++d) {
        contact_velocity[d] = velocity[d][i] - velocity[d][j] - rolling[d];
      }
      contact_velocity[0] += strain_rate * r[1];
      const double normal_velocity = dot<D>(contact_velocity, unit);
      contact::TangentialRecord<D> tangential;
      for (int d = 0; d < D; ++d) {
        tangential.velocity[d] = contact_velocity[d] - normal_velocity * unit[d];
      }
      tangential.stretch = stretch;
      const contact::ContactRecord record{overlap, distance, particles.radius[i],
                                          particles.radius[j], normal_velocity};
      const contact::NormalForce f = law.evaluate(record);
      tangential.normal_force = f.elastic + f.dissipative;
      const contact::TangentialForce<D> ft = law.evaluate_tangential(record, tangential);
      Vec<D> tangential_force;
      for (int d = 0; d < D; ++d) {
        tangential_force[d] = ft.elastic[d] + ft.dissipative[d];
        const double pair = (f.elastic + f.dissipative) * unit[d] + tangential_force[d];
        force[i][d] += pair;
        force[j][d] -= pair;
      }
      const std::array<double, 3> moment = cross(lift(unit), lift(tangential_force));
      for (int a = 0; a < 3; ++a) {
        torque[i][a] -= arm_i * moment[a] * inverse_inertia_mass;
        torque[j][a] -= arm_j * moment[a] * inverse_inertia_mass;
      }
      typename ReferenceHistory<D>::Pair& pair = kept.pairs[key];
      for (int d = 0; d < D; ++d) {
        pair.stretch[d] = sign * ft.stretch[d];
        pair.separation[d] = sign * r[d];
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < D; ++d) acceleration[d][i] = force[i][d] / particles.mass;
  }
}

}  // namespace granrheo
