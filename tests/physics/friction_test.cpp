// Frictional contacts (contact/tangential.hpp, integrate/friction.hpp) through the engine,
// against values derived from the equations.
//
// Two equal grains (R = 1/2, m = 1) approach head-on along x at relative speed v_n while both
// spin about z at w: their contact points slip along y at v_t = (a_i + a_j) w ~ w (lever arms
// a = R - delta/2), and the normal stays along x up to the small sideways drift the tangential
// impulse gives the centres. A tangential impulse J on the pair changes the slip by
//   dv_t = -J / m_t,   1/m_t = 1/m + 1/m + a^2/I + a^2/I
// (translation of both grains and rotation of both about z), with I = (2/5) m R^2 for spheres,
// 1/m_t = 2 + 5 = 7, and I = (1/2) m R^2 for disks, 1/m_t = 2 + 4 = 6 (a = R; delta/2R < 1e-3
// here).
//
// 1. Sliding (mu small, the slip never stops): |F_t| = mu |F_n| at every step, so the tangential
//    impulse, measured by the spin it gives each grain (I dw / a), is mu times the normal
//    impulse, measured by the momentum along x; and the slip falls by 7 mu J_n (spheres), 6 mu
//    J_n (disks). Without a normal dashpot F_n >= 0, so J_n = 2 m* v_n = v_n.
// 2. Sticking (mu = inf): the slip is a damped oscillator of mass m_t, spring kt and dashpot
//    eta_t that runs for the contact's duration t_c = pi / sqrt(2k/m - eta^2/m^2) (the linear
//    normal law, m* = 1/2; t_c = pi at k = eta = 1), from xi = 0 and slip v_t0:
//      v_t(t_c) / v_t0 = exp(-b t_c) [cos(W t_c) - (b / W) sin(W t_c)],
//      b = eta_t / (2 m_t), W = sqrt(kt / m_t - b^2)
//    the tangential restitution of the linear spring-dashpot (e.g. Schaefer, Dippel & Wolf,
//    J. Phys. I France 6, 5 (1996), eq. 14, for the same model). The stretch starts at zero at
//    the first step with an overlap, so the phase is late by up to one step: at dt = t_c / 3000
//    the ratio agrees to 3e-3 (the measured contact duration to 2 steps).
// 3. Without dashpots and with mu = inf, the energy of translation, rotation and both springs is
//    conserved while the contact lasts, to the scheme's second order: its largest deviation
//    during the contact falls by 4 (3 to 5 allowed) when dt halves.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>

#include "contact/laws.hpp"
#include "protocol/simulation.hpp"
#include "support.hpp"

namespace granrheo {
namespace {

constexpr double kRadius = 0.5;

struct Friction {
  double eta = 0.0;
  double kt = 2.0 / 7.0;
  double eta_t = 0.0;
  double mu = std::numeric_limits<double>::infinity();
};

template <int D>
protocol::Simulation<D> spinning_pair(double approach, double spin, const Friction& f, double dt) {
  Vec<D> a, b;
  a.fill(5.0);
  b.fill(5.0);
  a[0] = 4.0;
  b[0] = 5.0 + 0.02;
  auto particles = testing::grains_at<D>({a, b}, {kRadius, kRadius});
  particles.velocity[0][0] = 0.5 * approach;
  particles.velocity[0][1] = -0.5 * approach;
  const contact::AnyLaw law = contact::LinearFriction{contact::spring_dashpot(1.0, f.eta),
                                                      contact::CoulombSpringDashpot{f.kt, f.eta_t,
                                                                                    f.mu}};
  protocol::Simulation<D> simulation(std::move(particles),
                                     LeesEdwards<D>::periodic(Box<D>::cube(10.0)), law, dt, 0.3,
                                     1);
  // Spin about z: the last component in 3D, the only one in 2D.
  constexpr int z = Particles<D>::kSpinComponents - 1;
  for (std::size_t i = 0; i < 2; ++i) simulation.particles.spin[z][i] = spin;
  return simulation;
}

template <int D>
double inertia() {
  return Particles<D>::kInertiaFactor * kRadius * kRadius;
}

// Slip of the contact points along y: v_0y - v_1y + (a_0 w_0 + a_1 w_1) with n = -e_x from 1 to
// 0, evaluated with the grains' radii (the contact is over when it is read).
template <int D>
double slip(const Particles<D>& p) {
  constexpr int z = Particles<D>::kSpinComponents - 1;
  const std::size_t i = testing::index_of(p, 0), j = testing::index_of(p, 1);
  return p.velocity[1][i] - p.velocity[1][j] + kRadius * (p.spin[z][i] + p.spin[z][j]);
}

template <int D>
double gap(const Particles<D>& p) {
  const std::size_t i = testing::index_of(p, 0), j = testing::index_of(p, 1);
  double squared = 0.0;
  for (int d = 0; d < D; ++d) {
    const double r = p.position[d][j] - p.position[d][i];
    squared += r * r;
  }
  return std::sqrt(squared) - 2.0 * kRadius;
}

struct Outcome {
  double normal_impulse = 0.0;      // on grain 1 along x
  double tangential_impulse = 0.0;  // I |dw_0| / R
  double slip_before = 0.0, slip_after = 0.0;
  Step contact_steps = 0;
};

template <int D>
Outcome collide(protocol::Simulation<D>& simulation) {
  constexpr int z = Particles<D>::kSpinComponents - 1;
  const auto& p = simulation.particles;
  Outcome outcome;
  outcome.slip_before = slip(p);
  const double momentum_before = p.velocity[0][testing::index_of(p, 1)];
  const double spin_before = p.spin[z][testing::index_of(p, 0)];
  bool touched = false;
  for (Step n = 0; n < 1000000; ++n) {
    simulation.step(n);
    if (gap(p) < 0.0) {
      touched = true;
      ++outcome.contact_steps;
    } else if (touched) {
      break;
    }
  }
  outcome.normal_impulse = p.velocity[0][testing::index_of(p, 1)] - momentum_before;
  outcome.tangential_impulse =
      inertia<D>() * std::abs(p.spin[z][testing::index_of(p, 0)] - spin_before) / kRadius;
  outcome.slip_after = slip(p);
  return outcome;
}

template <int D>
void expect_sliding_impulse() {
  const double v_n = 0.001, w = 0.005, mu = 0.05;
  Friction f;
  f.mu = mu;
  auto simulation = spinning_pair<D>(v_n, w, f, 0.01);
  const Outcome o = collide<D>(simulation);
  const double inverse_mass_t = 2.0 + 2.0 * kRadius * kRadius / inertia<D>();
  std::cout << "[sliding] D=" << D << " J_n=" << o.normal_impulse
            << " J_t/(mu J_n)=" << o.tangential_impulse / (mu * o.normal_impulse)
            << " slip " << o.slip_before << " -> " << o.slip_after << "\n";
  EXPECT_NEAR(o.normal_impulse, v_n, 1e-3 * v_n);  // elastic normal law: 2 m* v_n
  EXPECT_NEAR(o.tangential_impulse, mu * o.normal_impulse, 1.5e-3 * mu * o.normal_impulse);
  EXPECT_GT(o.slip_after, 0.0);  // it slid throughout
  const double expected_drop = inverse_mass_t * mu * o.normal_impulse;
  EXPECT_NEAR(o.slip_before - o.slip_after, expected_drop, 2e-3 * expected_drop);
}

TEST(Friction, SlidingTangentialImpulseIsMuTimesNormalImpulseSpheres) {
  expect_sliding_impulse<3>();
}
TEST(Friction, SlidingTangentialImpulseIsMuTimesNormalImpulseDisks) {
  expect_sliding_impulse<2>();
}

template <int D>
void expect_sticking_restitution(double eta_t) {
  Friction f;
  f.eta = 1.0;
  f.eta_t = eta_t;
  const double t_c = M_PI;  // pi / sqrt(2 k / m - (eta / m)^2)... at k = eta = m = 1, m* = 1/2
  // A slip five times below the approach speed: the sideways drift of the centres it causes
  // lengthens |r_ij| by ~(drift)^2, which at the end of the contact, where the grains part at
  // e v_n = 4e-5, would end it early (by 3 steps at a slip equal to v_n).
  auto simulation = spinning_pair<D>(0.001, 0.0002, f, t_c / 3000.0);
  const Outcome o = collide<D>(simulation);
  const double inverse_mass_t = 2.0 + 2.0 * kRadius * kRadius / inertia<D>();
  const double m_t = 1.0 / inverse_mass_t;
  const double b = eta_t / (2.0 * m_t);
  const double big_w = std::sqrt(f.kt / m_t - b * b);
  const double expected =
      std::exp(-b * t_c) * (std::cos(big_w * t_c) - (b / big_w) * std::sin(big_w * t_c));
  const double ratio = o.slip_after / o.slip_before;
  std::cout << "[sticking] D=" << D << " eta_t=" << eta_t << " v_t(t_c)/v_t0=" << ratio
            << " expected " << expected << " contact " << o.contact_steps << " steps\n";
  EXPECT_NEAR(ratio, expected, 3e-3);
  EXPECT_NEAR(static_cast<double>(o.contact_steps), 3000.0, 2.0);
}

TEST(Friction, StickingTangentialRestitutionSpheres) {
  expect_sticking_restitution<3>(0.0);
  expect_sticking_restitution<3>(0.2);
}
TEST(Friction, StickingTangentialRestitutionDisks) {
  expect_sticking_restitution<2>(0.0);
  expect_sticking_restitution<2>(0.2);
}

// Largest |E - E_0| / E_0 while in contact, E from the observed step (springs at r_n, kinetic
// energy of translation and rotation at the full-step velocities).
template <int D>
double energy_deviation(double dt) {
  Friction f;  // no dashpots, mu = inf
  auto simulation = spinning_pair<D>(0.01, 0.01, f, dt);
  double initial = 0.0, deviation = 0.0;
  bool touched = false;
  for (Step n = 0; n < 1000000; ++n) {
    const StressSample s = simulation.step_observed(n);
    const double energy = s.kinetic_energy + s.elastic_energy;
    if (n == 0) initial = energy;
    if (s.contact_number > 0.0) {
      touched = true;
      deviation = std::max(deviation, std::abs(energy - initial) / initial);
    } else if (touched) {
      break;
    }
  }
  return deviation;
}

TEST(Friction, EnergyConservedToSecondOrderWithoutDashpots) {
  const double coarse = energy_deviation<3>(0.02), fine = energy_deviation<3>(0.01);
  std::cout << "[energy] dt 0.02: " << coarse << ", dt 0.01: " << fine << "\n";
  EXPECT_LT(coarse, 1e-3);
  EXPECT_GT(coarse / fine, 3.0);
  EXPECT_LT(coarse / fine, 5.0);
}

}  // namespace
}  // namespace granrheo
