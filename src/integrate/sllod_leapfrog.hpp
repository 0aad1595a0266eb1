// Leapfrog integration of the SLLOD equations (paper eqs. 3-4) with a velocity predictor for
// the dashpot.
//
//   dr_i/dt = p_i/m + gamma_dot(t) y_i e_x
//   dp_i/dt = F_i(r, v) - gamma_dot(t) p_i,y e_x
//
// State at step n: positions r_n, half-step peculiar velocities v_{n-1/2} and the acceleration
// a_{n-1} of the previous evaluation. One step:
//   1. v*_n      = v_{n-1/2} + (dt/2) a_{n-1}       predicted full-step velocity
//   2. a_n       = [F(r_n, v*_n) - gamma_dot_n m v*_n,y e_x] / m
//      repeated `corrections` times with v*_n = v_{n-1/2} + (dt/2) a_n (fixed point of the
//      implicit full-step velocity v_n = v_{n-1/2} + (dt/2) a(r_n, v_n))
//   3. v_{n+1/2} = v_{n-1/2} + dt a_n               kick (leapfrog)
//   4. r_{n+1}   = r_n + dt v_{n+1/2} + (gamma_{n+1} - gamma_n)(y_n + (dt/2) v_{n+1/2,y}) e_x
// For velocity-independent forces this is exactly the leapfrog / velocity Verlet scheme
// (symplectic, second order). The dashpot and the SLLOD term depend on velocity; feeding them
// the half-step velocity v_{n-1/2}, as LAMMPS does, lags the damping by half a step and makes
// it first order: at the paper's dt = 0.2 a collision lasts only ~16 steps, and the
// restitution coefficient drops from exp(-pi) = 0.0432 to 0.018. With the predictor alone
// (corrections = 0) the scheme is second order and gives e = 0.0387 at dt = 0.2 (-10%, mean over
// contact onsets); one correction (the default) gives 0.0457 (+6%), 0.0435 (+0.7%) at dt = 0.1
// and 0.0432 at dt = 0.01, for one extra force evaluation per step (tests/physics).
// The streaming drift in step 4 uses the exact strain increment and the midpoint y, so the
// affine part is integrated exactly whatever gamma(t) is.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/particles.hpp"
#include "core/time.hpp"
#include "integrate/contact_forces.hpp"
#include "neighbor/verlet_list.hpp"
#include "space/lees_edwards.hpp"

namespace granrheo {

template <int D, class Law>
class SllodLeapfrog {
 public:
  // `corrections`: fixed-point updates of the dashpot velocity per step (see above).
  SllodLeapfrog(double dt, Law law, int corrections = 1)
      : dt_(dt), law_(law), corrections_(corrections) {}

  double dt() const { return dt_; }
  // The contacts of the last step, at its positions r_n (what the observables of step n saw).
  const ContactSet<D>& contacts() const { return contacts_; }
  const Law& law() const { return law_; }

  // Advances from step n to n + 1. With `observables`, the per-grain stress shares at t_n are
  // recorded (the forces of step 2 and the full-step velocity v_n = v_{n-1/2} + dt/2 a_n).
  void step(Particles<D>& particles, LeesEdwards<D>& boundary, VerletList<D>& list, Step n,
            GrainObservables* observables = nullptr) {
    const std::size_t count = particles.size();
    const double t = time_at(n, dt_);
    boundary.set_time(t);
    if (list.needs_rebuild()) list.build(particles, boundary);
    list.update_images(boundary);
    const double strain_rate = boundary.strain_rate();
    const double half_dt = 0.5 * dt_;

    for (int d = 0; d < D; ++d) predicted_[d].resize(count);
    // 1. predicted full-step velocity from the previous acceleration, then `corrections_`
    //    fixed-point updates from the new one; the last evaluation is the step's force.
    for (int pass = 0; pass <= corrections_; ++pass) {
      predict_full_step_velocity(particles);
      evaluate(particles, list, strain_rate, pass == 0,
               pass == corrections_ ? observables : nullptr);
    }
    if (observables != nullptr) record_kinetic(particles, *observables);

    // 3-4. kick and drift, tracking the non-affine displacement for the neighbor list
    const double strain_increment = boundary.strain_at(time_at(n + 1, dt_)) - boundary.strain();
    auto& displacement = list.displacement_arrays();
    double max_displacement_squared = 0.0;
#pragma omp parallel for schedule(static) reduction(max : max_displacement_squared)
    for (std::size_t i = 0; i < count; ++i) {
      double displacement_squared = 0.0;
      for (int d = 0; d < D; ++d) {
        const double v = particles.velocity[d][i] + dt_ * particles.acceleration[d][i];
        particles.velocity[d][i] = v;
        displacement[d][i] += dt_ * v;
        displacement_squared += displacement[d][i] * displacement[d][i];
      }
      // paper eq. (3): streaming along x with the local y (at the midpoint of the step)
      const double y_mid = particles.position[1][i] + half_dt * particles.velocity[1][i];
      for (int d = 0; d < D; ++d) particles.position[d][i] += dt_ * particles.velocity[d][i];
      particles.position[0][i] += strain_increment * y_mid;
      max_displacement_squared = std::max(max_displacement_squared, displacement_squared);
    }
    list.set_max_displacement(std::sqrt(max_displacement_squared));
    list.record_strain_increment(strain_increment);
  }

 private:
  void predict_full_step_velocity(const Particles<D>& particles) {
    const std::size_t count = particles.size();
    const double half_dt = 0.5 * dt_;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < count; ++i) {
      for (int d = 0; d < D; ++d) {
        predicted_[d][i] = particles.velocity[d][i] + half_dt * particles.acceleration[d][i];
      }
    }
  }

  // 2. a_n from the forces at r_n and the predicted velocity, plus the SLLOD term.
  // The positions are fixed during the step: the first evaluation finds the contacts and
  // their geometry, the corrections reuse them.
  void evaluate(Particles<D>& particles, const VerletList<D>& list, double strain_rate, bool first,
                GrainObservables* observables) {
    const std::size_t count = particles.size();
    ConstArrays<D> predicted;
    MutableArrays<D> acceleration;
    for (int d = 0; d < D; ++d) {
      predicted[d] = predicted_[d].data();
      acceleration[d] = particles.acceleration[d].data();
    }
    if (first && observables != nullptr) {
      contacts_.template find_and_apply<true>(particles, predicted, list, strain_rate, law_,
                                              acceleration, observables);
    } else if (first) {
      contacts_.template find_and_apply<false>(particles, predicted, list, strain_rate, law_,
                                               acceleration, nullptr);
    } else if (observables != nullptr) {
      contacts_.template apply<true>(particles, predicted, list, strain_rate, law_, acceleration,
                                     observables);
    } else {
      contacts_.template apply<false>(particles, predicted, list, strain_rate, law_, acceleration,
                                      nullptr);
    }
    // paper eq. (4): the SLLOD term -gamma_dot p_y e_x
    double* ax = particles.acceleration[0].data();
    const double* vy = predicted_[1].data();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < count; ++i) ax[i] -= strain_rate * vy[i];
  }

  void record_kinetic(const Particles<D>& particles, GrainObservables& observables) const {
    const std::size_t count = particles.size();
    const double half_dt = 0.5 * dt_;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < count; ++i) {
      std::array<double, D> v;
      for (int d = 0; d < D; ++d) {
        v[d] = particles.velocity[d][i] + half_dt * particles.acceleration[d][i];
      }
      double squared = 0.0;
      for (int d = 0; d < D; ++d) squared += v[d] * v[d];
      observables.kinetic_xy[i] = particles.mass * v[0] * v[1];
      observables.kinetic_trace[i] = particles.mass * squared;
    }
  }

  double dt_;
  Law law_;
  int corrections_;
  std::array<std::vector<double>, D> predicted_;
  ContactSet<D> contacts_;
};

}  // namespace granrheo
