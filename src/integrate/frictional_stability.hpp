// Linear stability of the integrator for a frictional law: the linearised step map itself.
//
// For the normal laws each contact's stiffness and damping share one matrix L, so a mode is a
// scalar oscillator and step_map (integrate/stability.hpp) decides it. A frictional contact adds
// a tangential spring and dashpot (kt / eta_t differs from k / eta, so stiffness and damping no
// longer share their eigenvectors), couples translations to spins, and its corrections are
// relaxed grain by grain (SllodLeapfrog::relax_prediction, theta = m / (m + dt d)). No scalar
// mode stands for that. This check runs the scheme's own steps on small displacements x and
// rotation angles q about the packing instead:
//   P = U + B/2;  A = f(X, P);  `corrections` times: P = theta (U + A/2) + (1 - theta) P,
//   A = f(X, P);  U' = U + A;  X' = X + U';  B' = A,
// on X = (x, q), U = dt (v, w) and B, A = dt^2 (a, alpha), with the forces of the linearised
// contacts (k_n, eta_n along n; kt, eta_t on the tangential displacement
//   u_t = (1 - n n^T)(x_i - x_j) - (a_i q_i + a_j q_j) x n
// of the contact points, integrate/friction.hpp's kinematics at lever arms a = R - delta/2) and
// torques tau_i = -a_i n x F_t, tau_j = -a_j n x F_t. Every contact is held sticking: a sliding
// contact has neither tangential spring nor tangential dashpot, and its damping is what drives
// the explicit corrections beyond their limit. The geometric stiffness and the SLLOD coupling
// are left out, as in stability.hpp.
//
// The map is iterated from a fixed pseudo-random displacement at rest (U = B = 0) and rescaled
// every step; the mean growth per step of the square root of its energy m U^2 + dt^2 x K x
// (kinetic, at the half step, and elastic) over the last quarter of the steps estimates the
// spectral radius of the map. An energy, not a plain norm: the leapfrog keeps an
// undamped mode's energy to O(omega dt) while its coordinates swing from x to v and back, so a
// slow, barely damped mode does not read as growing within the window. The free modes (the
// packing's translation, grains without contacts, a grain spinning about its only contact's
// normal) have radius 1 with a Jordan block, but they carry no energy from rest (their velocity
// part is not driven by the others: the forces have no component along a common null vector of
// stiffness and damping). So a stable packing's growth tends to 1 or below, and an amplified
// mode of radius r stands out once r^steps is large against the start's share of it
// (~1/sqrt(grains)), for r above about 1.01 after the first check's 1000 steps.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "contact/contact_record.hpp"
#include "core/particles.hpp"
#include "integrate/contact_forces.hpp"
#include "integrate/friction.hpp"
#include "integrate/stability.hpp"

namespace granrheo {

// One linearised contact of the frictional check.
template <int D>
struct LinearisedContact {
  std::uint32_t i = 0, j = 0;
  std::array<double, D> normal{};
  friction::LeverArms arms;
  double weight = 1.0;  // the normal law's mode weight w (contact/contact_record.hpp)
};

// What the frictional check needs of a law and a step.
struct FrictionalScheme {
  double dt = 0.0;
  contact::ModeScale normal;      // k, eta per unit weight
  contact::ModeScale tangential;  // kt, eta_t per unit weight
  int corrections = 1;
};

template <int D>
class LinearisedFrictionalStep {
 public:
  static constexpr int S = Particles<D>::kSpinComponents;

  // Grains of one mass with moments of inertia `inertia`, and their contacts.
  LinearisedFrictionalStep(double mass, std::vector<double> inertia,
                           std::vector<LinearisedContact<D>> contacts)
      : grains_(inertia.size()),
        mass_(mass),
        inertia_(std::move(inertia)),
        contacts_(std::move(contacts)) {}

  // The contacts of `contacts` (found by its last first evaluation) at `particles`' radii,
  // weighed by `weight(i, j, overlap)`.
  template <class Weight>
  static LinearisedFrictionalStep of(const Particles<D>& particles, const ContactSet<D>& contacts,
                                     Weight&& weight) {
    std::vector<double> inertia(particles.size());
    for (std::size_t i = 0; i < inertia.size(); ++i) {
      inertia[i] =
          Particles<D>::kInertiaFactor * particles.mass * particles.radius[i] * particles.radius[i];
    }
    std::vector<LinearisedContact<D>> linearised;
    contacts.for_each_contact(inertia.size(), [&](std::uint32_t i, std::uint32_t j,
                                                  const std::array<double, D>& normal,
                                                  double overlap) {
      linearised.push_back({i, j, normal,
                            friction::lever_arms(particles.radius[i], particles.radius[j], overlap),
                            weight(i, j, overlap)});
    });
    return LinearisedFrictionalStep(particles.mass, std::move(inertia), std::move(linearised));
  }

  std::size_t contacts() const { return contacts_.size(); }

  // The estimated growth per step of the fastest mode after `steps` steps (see the header).
  // `state` (optional) starts the iteration where a previous check left it, and keeps its end.
  double growth_per_step(const FrictionalScheme& scheme, int steps,
                         std::vector<double>* state = nullptr) const {
    if (contacts_.empty() || steps < 4) return 0.0;
    const std::size_t t = grains_ * D, r = grains_ * S;
    // The relaxation of each grain's correction, as SllodLeapfrog's (sums of the first
    // evaluation: w max(eta, eta_t) and w eta_t a^2).
    std::vector<double> theta(grains_, 0.0), theta_spin(grains_, 0.0);
    for (const LinearisedContact<D>& c : contacts_) {
      const double largest = c.weight * std::max(scheme.normal.damping, scheme.tangential.damping);
      const double rotational = c.weight * scheme.tangential.damping;
      theta[c.i] += largest;
      theta[c.j] += largest;
      theta_spin[c.i] += rotational * c.arms.own * c.arms.own;
      theta_spin[c.j] += rotational * c.arms.other * c.arms.other;
    }
    for (std::size_t i = 0; i < grains_; ++i) {
      theta[i] = mass_ / (mass_ + scheme.dt * theta[i]);
      theta_spin[i] = inertia_[i] / (inertia_[i] + scheme.dt * theta_spin[i]);
    }
    // The state: X, U, B over translations (t) then spins (r).
    const std::size_t size = t + r;
    std::vector<double> x(size), u(size), b(size), p(size), a(size);
    if (state != nullptr && state->size() == 3 * size) {
      std::copy(state->begin(), state->begin() + size, x.begin());
      std::copy(state->begin() + size, state->begin() + 2 * size, u.begin());
      std::copy(state->begin() + 2 * size, state->end(), b.begin());
    } else {
      // At rest (see the header); Knuth's MMIX LCG, as contact_spectrum's start: reproducible on
      // any platform.
      std::uint64_t seed = 1;
      for (double& value : x) {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        value = static_cast<double>(seed >> 11) * 0x1.0p-53 - 0.5;
      }
    }
    // The energy of the state, per unit mass: m U^2 + dt^2 x K x, from the springs' share of
    // the first evaluation.
    std::vector<double> elastic(size), unit_mass(size);
    for (std::size_t i = 0; i < grains_; ++i) {
      for (int d = 0; d < D; ++d) unit_mass[i * D + d] = mass_;
      for (int s = 0; s < S; ++s) unit_mass[t + i * S + s] = inertia_[i];
    }
    const int measured_from = steps - steps / 4;
    double log_growth = 0.0, carried = 0.0;  // carried: the energy after the last rescale
    int measured = 0;
    for (int step = 0; step < steps; ++step) {
      for (std::size_t k = 0; k < size; ++k) p[k] = u[k] + 0.5 * b[k];
      accelerations(scheme, x, p, a, &elastic);
      double energy = 0.0, displacement = 0.0;
      for (std::size_t k = 0; k < size; ++k) {
        energy += unit_mass[k] * (u[k] * u[k] - x[k] * elastic[k]);
        displacement += unit_mass[k] * x[k] * x[k];
      }
      if (!std::isfinite(energy)) return INFINITY;
      if (!(energy > 0.0)) return 0.0;  // every mode with energy has died out
      if (step > 0 && step >= measured_from) {
        log_growth += 0.5 * std::log(energy / carried);
        ++measured;
      }
      // Rescaled by the energy and the displacement together: the free coordinates, which the
      // energy does not see, stay bounded while the other modes decay.
      const double scale = 1.0 / std::sqrt(energy + displacement);
      carried = energy * scale * scale;
      for (std::size_t k = 0; k < size; ++k) {
        x[k] *= scale;
        u[k] *= scale;
        b[k] *= scale;
        p[k] *= scale;
        a[k] *= scale;
      }
      for (int pass = 0; pass < scheme.corrections; ++pass) {
        for (std::size_t i = 0; i < grains_; ++i) {
          for (int d = 0; d < D; ++d) {
            const std::size_t k = i * D + d;
            p[k] = theta[i] * (u[k] + 0.5 * a[k]) + (1.0 - theta[i]) * p[k];
          }
          for (int s = 0; s < S; ++s) {
            const std::size_t k = t + i * S + s;
            p[k] = theta_spin[i] * (u[k] + 0.5 * a[k]) + (1.0 - theta_spin[i]) * p[k];
          }
        }
        accelerations(scheme, x, p, a);
      }
      for (std::size_t k = 0; k < size; ++k) {
        u[k] += a[k];
        x[k] += u[k];
        b[k] = a[k];
      }
    }
    if (state != nullptr) {
      state->assign(x.begin(), x.end());
      state->insert(state->end(), u.begin(), u.end());
      state->insert(state->end(), b.begin(), b.end());
    }
    return std::exp(log_growth / measured);
  }

 private:
  // a = dt^2 M^-1 f(x, v) with p = dt v: the linearised contact forces and torques; `elastic`
  // (optional) gets the springs' share alone, -dt^2 M^-1 K x.
  void accelerations(const FrictionalScheme& scheme, const std::vector<double>& x,
                     const std::vector<double>& p, std::vector<double>& a,
                     std::vector<double>* elastic = nullptr) const {
    const std::size_t t = grains_ * D;
    std::fill(a.begin(), a.end(), 0.0);
    if (elastic != nullptr) std::fill(elastic->begin(), elastic->end(), 0.0);
    const double dt = scheme.dt, dt2 = dt * dt;
    for (const LinearisedContact<D>& c : contacts_) {
      friction::Spin<D> angle_i, angle_j, spin_i, spin_j;
      for (int s = 0; s < S; ++s) {
        angle_i[s] = x[t + c.i * S + s];
        angle_j[s] = x[t + c.j * S + s];
        spin_i[s] = p[t + c.i * S + s];
        spin_j[s] = p[t + c.j * S + s];
      }
      std::array<double, D> dx, dp;
      double dx_n = 0.0, dp_n = 0.0;
      for (int d = 0; d < D; ++d) {
        dx[d] = x[c.i * D + d] - x[c.j * D + d];
        dp[d] = p[c.i * D + d] - p[c.j * D + d];
        dx_n += dx[d] * c.normal[d];
        dp_n += dp[d] * c.normal[d];
      }
      const auto u_t = friction::tangential_velocity<D>(
          dx, friction::contact_spin<D>(c.arms, angle_i, angle_j), c.normal);
      const auto p_t = friction::tangential_velocity<D>(
          dp, friction::contact_spin<D>(c.arms, spin_i, spin_j), c.normal);
      const double w = c.weight;
      const double normal_spring = -w * scheme.normal.stiffness * dt2 * dx_n;
      const double normal_force = normal_spring - w * scheme.normal.damping * dt * dp_n;
      std::array<double, D> tangential_spring, tangential_force;
      for (int d = 0; d < D; ++d) {
        tangential_spring[d] = -w * scheme.tangential.stiffness * dt2 * u_t[d];
        tangential_force[d] = tangential_spring[d] - w * scheme.tangential.damping * dt * p_t[d];
      }
      add_pair(c, normal_force, tangential_force, a);
      if (elastic != nullptr) add_pair(c, normal_spring, tangential_spring, *elastic);
    }
  }

  // The pair's force F_n n + F_t on i and its opposite on j, and their torques -a n x F_t.
  void add_pair(const LinearisedContact<D>& c, double normal_force,
                const std::array<double, D>& tangential_force, std::vector<double>& a) const {
    const std::size_t t = grains_ * D;
    for (int d = 0; d < D; ++d) {
      const double f = normal_force * c.normal[d] + tangential_force[d];
      a[c.i * D + d] += f / mass_;
      a[c.j * D + d] -= f / mass_;
    }
    const friction::Spin<D> n_cross_f = friction::normal_cross<D>(c.normal, tangential_force);
    for (int s = 0; s < S; ++s) {
      a[t + c.i * S + s] -= c.arms.own * n_cross_f[s] / inertia_[c.i];
      a[t + c.j * S + s] -= c.arms.other * n_cross_f[s] / inertia_[c.j];
    }
  }

  std::size_t grains_;
  double mass_;
  std::vector<double> inertia_;
  std::vector<LinearisedContact<D>> contacts_;
};

}  // namespace granrheo
