// Tangential contact force with a contact history: the Cundall-Strack spring, dashpot and
// Coulomb slider (Cundall & Strack, Geotechnique 29, 47 (1979)), in the form of LAMMPS's
// gran/hooke/history and gran/hertz/history (Silbert et al., PRE 64, 051302 (2001), eqs. 3-4).
//
//   F_t = -w (kt xi + eta_t v_t),   |F_t| <= mu |F_n|
//
// xi is the spring's stretch: the tangential displacement of the contact points accumulated
// since the contact formed (integrate/friction.hpp keeps it per contact), v_t the tangential
// relative velocity of the contact points, w the normal law's mode weight (1 for the linear
// law; sqrt(R* delta) for the Hertzian one, Mindlin's stiffness growing with the contact
// radius, as LAMMPS's hertz/history scales kt and gamma_t). F_n is the whole normal force,
// spring and dashpot (LAMMPS's convention; it can be tensile while the grains separate, and
// |F_n| bounds the slider either way). When the trial force exceeds the Coulomb limit, the
// contact slides: F_t is cut to mu |F_n| along itself and xi to the stretch that gives that
// force with the same dashpot term, xi' = -(F_t / w + eta_t v_t) / kt.
//
// Units: kt in the units of k (force per length for the linear law), eta_t in those of eta.
#pragma once

#include <array>
#include <cmath>

namespace granrheo::contact {

// What a tangential law sees of one contact besides its ContactRecord.
template <int D>
struct TangentialRecord {
  std::array<double, D> velocity{};  // v_t, in the tangent plane
  std::array<double, D> stretch{};   // xi, in the tangent plane
  double normal_force = 0.0;         // F_n = f_el + f_dis, along n_ij
};

// The tangential force split as the stress splits it (paper eq. 7): elastic = -w kt xi' (the
// spring after a slide), dissipative = -w eta_t v_t; their sum is the force on grain i.
template <int D>
struct TangentialForce {
  std::array<double, D> elastic{};
  std::array<double, D> dissipative{};
  std::array<double, D> stretch{};  // xi', what the contact keeps for the next step
  bool sliding = false;
};

struct CoulombSpringDashpot {
  double kt = 2.0 / 7.0;
  double eta_t = 0.5;
  double mu = 0.5;

  template <int D>
  TangentialForce<D> evaluate(const TangentialRecord<D>& t, double weight) const {
    const double stiffness = weight * kt;
    const double damping = weight * eta_t;
    TangentialForce<D> f;
    double squared = 0.0;
    std::array<double, D> trial;
    for (int d = 0; d < D; ++d) {
      f.dissipative[d] = -damping * t.velocity[d];
      trial[d] = -stiffness * t.stretch[d] + f.dissipative[d];
      squared += trial[d] * trial[d];
    }
    const double limit = mu * std::abs(t.normal_force);
    if (squared > limit * limit) {
      f.sliding = true;
      const double scale = limit / std::sqrt(squared);
      for (int d = 0; d < D; ++d) {
        f.elastic[d] = scale * trial[d] - f.dissipative[d];
        // A Hertzian contact at zero overlap has no spring (w = 0) and keeps no stretch.
        f.stretch[d] = stiffness > 0.0 ? -f.elastic[d] / stiffness : 0.0;
      }
    } else {
      for (int d = 0; d < D; ++d) {
        f.elastic[d] = -stiffness * t.stretch[d];
        f.stretch[d] = t.stretch[d];
      }
    }
    return f;
  }

  // The spring's energy (1/2) w kt |xi|^2.
  template <int D>
  double energy(const std::array<double, D>& stretch, double weight) const {
    double squared = 0.0;
    for (int d = 0; d < D; ++d) squared += stretch[d] * stretch[d];
    return 0.5 * weight * kt * squared;
  }

  // Stiffness and damping of a sticking contact's tangential modes, before the weight w.
  double stiffness_scale() const { return kt; }
  double damping_scale() const { return eta_t; }
};

}  // namespace granrheo::contact
