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
//
// A frictional law (contact/frictional_contact.hpp) adds the spins w, integrated alongside the
// velocities in the same way: the predictor w*_n = w_{n-1/2} + (dt/2) alpha_{n-1}, the same
// corrections (the tangential dashpot depends on the spins as the normal one on the velocities),
// the kick w_{n+1/2} = w_{n-1/2} + dt alpha_n, with alpha = torque / I. The contacts' stretches
// are advanced at the first evaluation of each step by the drift from n-1 to n
// (integrate/friction.hpp), and kept across list rebuilds (neighbor/pair_history.hpp).
#pragma once

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/particles.hpp"
#include "core/threads.hpp"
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
      : dt_(dt), law_(law), corrections_(corrections) {
    if (corrections < 0) throw std::invalid_argument("SllodLeapfrog: corrections must be >= 0");
  }

  double dt() const { return dt_; }
  // The contacts of the last step, at its positions r_n (what the observables of step n saw).
  const ContactSet<D>& contacts() const { return contacts_; }
  const Law& law() const { return law_; }

  static constexpr bool kFrictional = contact::is_frictional_v<Law>;
  static constexpr int S = Particles<D>::kSpinComponents;

  // The contacts' history (frictional laws; empty otherwise): the stretch and last separation
  // of each pair in contact, per entry of the list it was synchronised with.
  const PairHistory<D, 2 * D>& history() const { return history_; }

  // The state a frictional run's checkpoint needs beyond the grains and the list.
  template <class Archive>
  void visit_state(Archive& archive) {
    if constexpr (kFrictional) {
      history_.visit_state(archive);
      archive("history_builds", history_builds_);
    }
  }

  // Whether the state read by visit_state belongs to `list` (a checkpoint's consistency check):
  // a frictional history for the list's current build, one slot per entry, or none yet (before
  // the first step).
  bool state_fits(const VerletList<D>& list) const {
    if constexpr (kFrictional) {
      if (history_builds_ == -1) return true;
      return history_builds_ == list.builds() && history_.fits(list);
    } else {
      return true;
    }
  }

  // Advances from step n to n + 1. With `observables`, the parts of the stress sums at t_n are
  // recorded (the forces of step 2 and the full-step velocity v_n = v_{n-1/2} + dt/2 a_n).
  void step(Particles<D>& particles, LeesEdwards<D>& boundary, VerletList<D>& list, Step n,
            StepObservables* observables = nullptr) {
    const std::size_t count = particles.size();
    const double t = time_at(n, dt_);
    boundary.set_time(t);
    if constexpr (kFrictional) {
      if (!particles.rotates()) {
        throw std::invalid_argument("a frictional contact law needs rotating grains");
      }
      // A list built elsewhere (the run's first, a restart's) starts with no history.
      if (history_builds_ != list.builds()) {
        history_.reset(list);
        history_builds_ = list.builds();
      }
      if (list.needs_rebuild()) {
        history_.save(list, particles);
        list.build(particles, boundary);
        history_.restore(list, particles);
        history_builds_ = list.builds();
      }
      history_.begin_evaluation();
      for (int a = 0; a < S; ++a) predicted_spin_[a].resize(count);
      translational_damping_.resize(count);
      rotational_damping_.resize(count);
      for (int commit = 0; commit < 2; ++commit) {
        FrictionPass<D>& pass = friction_passes_[commit];
        for (int a = 0; a < S; ++a) {
          pass.spin[a] = predicted_spin_[a].data();
          pass.half_step_spin[a] = particles.spin[a].data();
          pass.torque[a] = particles.spin_acceleration[a].data();
        }
        pass.history = &history_;
        pass.translational_damping = translational_damping_.data();
        pass.rotational_damping = rotational_damping_.data();
        pass.dt = dt_;
        pass.commit = commit == 1;
      }
    } else {
      if (list.needs_rebuild()) list.build(particles, boundary);
    }
    list.update_images(boundary);
    for (int d = 0; d < D; ++d) predicted_[d].resize(count);
    contacts_.prepare(count, list, observables, kFrictional);
    if (observables != nullptr) observables->kinetic_parts.resize(kinetic_blocks(count));
    thread_max_displacement_squared_.assign(static_cast<std::size_t>(omp_get_max_threads()), 0.0);

    const StepContext context{particles, list, boundary.strain_rate(),
                              boundary.strain_at(time_at(n + 1, dt_)) - boundary.strain(),
                              observables};
    // The whole step is one parallel region: its loops are orphaned worksharing loops (below),
    // so a step pays for one region and a barrier per loop or phase, not a region per loop
    // (their costs: docs/performance.md). One thread runs the same loops without a
    // region; inside another region (an ensemble's sample) a team of one keeps the loops from
    // binding to the outer team.
    if (threads_available()) {
#pragma omp parallel
      step_in_team(context);
    } else if (omp_get_level() > 0) {
#pragma omp parallel num_threads(1)
      step_in_team(context);
    } else {
      step_in_team(context);
    }
    const double max_displacement_squared = *std::max_element(
        thread_max_displacement_squared_.begin(), thread_max_displacement_squared_.end());
    list.set_max_displacement(std::sqrt(max_displacement_squared));
    list.record_strain_increment(context.strain_increment);
  }

 private:
  struct StepContext {
    Particles<D>& particles;
    VerletList<D>& list;
    double strain_rate;
    double strain_increment;  // gamma_{n+1} - gamma_n
    StepObservables* observables;
  };

  // The spins' share of the grain loops (frictional laws). The torque sums of the evaluation
  // just made become alpha = torque / I (the pass added tau / (c m); I = c m R^2); then a
  // correction predicts w* = w + (dt/2) alpha and zeroes the sums for the next pass, and the
  // step's last evaluation kicks, w += dt alpha (after the kinetic sums have seen w_n).
  static void torque_to_spin_acceleration(Particles<D>& particles, std::size_t i) {
    const double radius = particles.radius[i];
    const double inverse_squared = 1.0 / (radius * radius);
    for (int a = 0; a < S; ++a) particles.spin_acceleration[a][i] *= inverse_squared;
  }
  // A frictional law's correction, relaxed grain by grain: the plain fixed point v + (dt/2) a
  // weighted by theta = m / (m + dt d) against the last prediction (spins: I / (I + dt e)), with
  // d and e the grain's damping sums of the first evaluation (FrictionPass). The iteration
  // solves (M + (dt/2) C) v = M v_{n-1/2} + (dt/2) F_el for the dashpots' matrix C; the plain
  // fixed point converges only while (dt/2) M^-1 C has its eigenvalues below 1, which the
  // tangential dashpots of a frictional packing exceed at the paper's dt. Weighted, it is the
  // splitting (M + dt D) v' = M v_{n-1/2} + (dt/2) F(v) + dt D v with D = diag(d, e), which
  // converges whenever C <= 4 D (a splitting S - N converges when S + N is positive definite,
  // here M + (dt/2)(4 D - C)): C is at most twice its block diagonal (as any sum of B^T W B
  // terms over pairs is; the same with j's sign flipped is positive semi-definite), and each
  // grain's block at most twice its translational and rotational parts, bounded by d and e.
  // Every estimate is v_n + O(dt^2), so the step stays second order.
  void relax_prediction(Particles<D>& particles, std::size_t i) {
    const double half_dt = 0.5 * dt_;
    const double mass = particles.mass;
    const double theta = mass / (mass + dt_ * translational_damping_[i]);
    for (int d = 0; d < D; ++d) {
      const double fixed_point = particles.velocity[d][i] + half_dt * particles.acceleration[d][i];
      predicted_[d][i] = theta * fixed_point + (1.0 - theta) * predicted_[d][i];
      particles.acceleration[d][i] = 0.0;
    }
    torque_to_spin_acceleration(particles, i);
    const double radius = particles.radius[i];
    const double inertia = Particles<D>::kInertiaFactor * mass * radius * radius;
    const double theta_spin = inertia / (inertia + dt_ * rotational_damping_[i]);
    for (int a = 0; a < S; ++a) {
      const double fixed_point = particles.spin[a][i] + half_dt * particles.spin_acceleration[a][i];
      predicted_spin_[a][i] = theta_spin * fixed_point + (1.0 - theta_spin) * predicted_spin_[a][i];
      particles.spin_acceleration[a][i] = 0.0;
    }
  }
  void kick_spin(Particles<D>& particles, std::size_t i) const {
    for (int a = 0; a < S; ++a) particles.spin[a][i] += dt_ * particles.spin_acceleration[a][i];
  }

  // The body of step(), run by every thread of the team. Each grain loop is fused with its
  // neighbours (the SLLOD term with the next prediction or the kick), element by element in the
  // order of the separate loops, so the bits are those of one loop after another.
  void step_in_team(const StepContext& context) {
    Particles<D>& particles = context.particles;
    const std::size_t count = particles.size();
    const double half_dt = 0.5 * dt_;
    const double strain_rate = context.strain_rate;
    StepObservables* observables = context.observables;
    ConstArrays<D> predicted;
    MutableArrays<D> acceleration;
    for (int d = 0; d < D; ++d) {
      predicted[d] = predicted_[d].data();
      acceleration[d] = particles.acceleration[d].data();
    }
    double* ax = acceleration[0];
    const double* predicted_vy = predicted_[1].data();

    // 1. predicted full-step velocity from the previous acceleration, which is then zeroed
    //    for the evaluation's sums.
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < count; ++i) {
      for (int d = 0; d < D; ++d) {
        predicted_[d][i] = particles.velocity[d][i] + half_dt * particles.acceleration[d][i];
        particles.acceleration[d][i] = 0.0;
      }
      if constexpr (kFrictional) {
        for (int a = 0; a < S; ++a) {
          predicted_spin_[a][i] =
              particles.spin[a][i] + half_dt * particles.spin_acceleration[a][i];
          particles.spin_acceleration[a][i] = 0.0;
        }
        translational_damping_[i] = 0.0;
        rotational_damping_[i] = 0.0;
      }
    }
    // 2. the evaluations: the first finds the contacts at r_n; `corrections_` fixed-point
    //    updates v*_n = v_{n-1/2} + (dt/2) a_n follow, each with the SLLOD term of the one
    //    before; the last evaluation is the step's force.
    for (int pass = 0; pass <= corrections_; ++pass) {
      const bool last = pass == corrections_;
      const FrictionPass<D>* friction = nullptr;
      if constexpr (kFrictional) friction = &friction_passes_[last ? 1 : 0];
      evaluate_in_team(particles, predicted, context.list, strain_rate, pass == 0,
                       last ? observables : nullptr, acceleration, friction);
      if (last) break;
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < count; ++i) {
        ax[i] -= strain_rate * predicted_vy[i];  // paper eq. (4): the SLLOD term -gamma_dot p_y
        if constexpr (kFrictional) {
          relax_prediction(particles, i);
        } else {
          for (int d = 0; d < D; ++d) {
            predicted_[d][i] = particles.velocity[d][i] + half_dt * particles.acceleration[d][i];
            particles.acceleration[d][i] = 0.0;
          }
        }
      }
    }

    // 3-4. the SLLOD term of the last evaluation, the kinetic terms at v_n, then kick and
    //      drift, tracking the non-affine displacement for the neighbor list. The grains go in
    //      fixed blocks, which hold the kinetic sums of an output step.
    auto& displacement = context.list.displacement_arrays();
    const double strain_increment = context.strain_increment;
    double max_displacement_squared = 0.0;
    const std::size_t blocks = kinetic_blocks(count);
#pragma omp for schedule(static) nowait
    for (std::size_t block = 0; block < blocks; ++block) {
      KineticSums kinetic;
      const std::size_t end = std::min(count, (block + 1) * kKineticBlock);
      for (std::size_t i = block * kKineticBlock; i < end; ++i) {
        ax[i] -= strain_rate * predicted_vy[i];  // paper eq. (4)
        if constexpr (kFrictional) torque_to_spin_acceleration(particles, i);
        if (observables != nullptr) add_kinetic(particles, i, kinetic);
        if constexpr (kFrictional) kick_spin(particles, i);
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
      if (observables != nullptr) observables->kinetic_parts[block] = kinetic;
    }
    // A maximum is the same in any order: each thread's, combined after the region.
    thread_max_displacement_squared_[static_cast<std::size_t>(omp_get_thread_num())] =
        max_displacement_squared;
  }

  // 2. contact forces / m at r_n and the predicted velocity, added to the zeroed acceleration.
  // The positions are fixed during the step: the first evaluation finds the contacts and
  // their geometry, the corrections reuse them.
  void evaluate_in_team(const Particles<D>& particles, ConstArrays<D> predicted,
                        const VerletList<D>& list, double strain_rate, bool first,
                        StepObservables* observables, MutableArrays<D> acceleration,
                        const FrictionPass<D>* friction) {
    if (first && observables != nullptr) {
      contacts_.template find_and_add_in_team<true>(particles, predicted, list, strain_rate, law_,
                                                    acceleration, observables, friction);
    } else if (first) {
      contacts_.template find_and_add_in_team<false>(particles, predicted, list, strain_rate, law_,
                                                     acceleration, nullptr, friction);
    } else if (observables != nullptr) {
      contacts_.template add_in_team<true>(particles, predicted, list, strain_rate, law_,
                                           acceleration, observables, friction);
    } else {
      contacts_.template add_in_team<false>(particles, predicted, list, strain_rate, law_,
                                            acceleration, nullptr, friction);
    }
  }

  // Grains per block of the kick loop: small enough that up to 16 threads share N = 4000 (16
  // blocks, the last of 160 grains).
  static constexpr std::size_t kKineticBlock = 256;
  static std::size_t kinetic_blocks(std::size_t count) {
    return (count + kKineticBlock - 1) / kKineticBlock;
  }

  // Adds grain i's kinetic terms at the full-step velocity v_n = v_{n-1/2} + (dt/2) a_n.
  void add_kinetic(const Particles<D>& particles, std::size_t i, KineticSums& kinetic) const {
    const double half_dt = 0.5 * dt_;
    std::array<double, D> v;
    for (int d = 0; d < D; ++d) {
      v[d] = particles.velocity[d][i] + half_dt * particles.acceleration[d][i];
    }
    double squared = 0.0;
    for (int d = 0; d < D; ++d) squared += v[d] * v[d];
    kinetic.xy += particles.mass * v[0] * v[1];
    kinetic.trace += particles.mass * squared;
    if constexpr (kFrictional) {
      // w_n = w_{n-1/2} + (dt/2) alpha_n (advance_spin has made alpha_n, not yet kicked: the
      // kick loop calls this before the kick) and I = c m R^2.
      double spin_squared = 0.0;
      for (int a = 0; a < S; ++a) {
        const double w = particles.spin[a][i] + half_dt * particles.spin_acceleration[a][i];
        spin_squared += w * w;
      }
      const double radius = particles.radius[i];
      kinetic.rotational +=
          Particles<D>::kInertiaFactor * particles.mass * radius * radius * spin_squared;
    }
  }

  double dt_;
  Law law_;
  int corrections_;
  std::array<std::vector<double>, D> predicted_;
  std::array<std::vector<double>, S> predicted_spin_;  // frictional laws: w*_n
  // Frictional laws, per grain: the damping sums of the relaxed corrections (relax_prediction).
  std::vector<double> translational_damping_, rotational_damping_;
  PairHistory<D, 2 * D> history_;                   // frictional laws
  std::int64_t history_builds_ = -1;                // the list build the history belongs to
  std::array<FrictionPass<D>, 2> friction_passes_;  // a step's evaluations: other, last
  ContactSet<D> contacts_;
  std::vector<double> thread_max_displacement_squared_;  // per thread, combined after a step
};

}  // namespace granrheo
