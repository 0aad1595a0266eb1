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
  bool hertz = false;  // Hertz-Mindlin (contact.law = "hertz-mindlin") instead of linear-friction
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
  const contact::CoulombSpringDashpot tangential{f.kt, f.eta_t, f.mu};
  const contact::AnyLaw law =
      f.hertz ? contact::AnyLaw(contact::HertzMindlin{contact::hertz(1.0, f.eta), tangential})
              : contact::AnyLaw(
                    contact::LinearFriction{contact::spring_dashpot(1.0, f.eta), tangential});
  protocol::Simulation<D> simulation(std::move(particles),
                                     LeesEdwards<D>::periodic(Box<D>::cube(10.0)), law, dt, 0.3, 1);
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
void expect_sliding_impulse(bool hertz) {
  // The spin measures the impulse through the lever arm R, not R - delta/2: a Hertzian contact
  // overlaps more at the same speed (delta_max ~ v^(4/5), 4.4e-3 at v_n = 1e-3), so it
  // approaches more slowly to keep delta / 2R below 1e-3 (delta_max = 9e-4 at 1.5e-4).
  const double v_n = hertz ? 1.5e-4 : 0.001, w = 0.005, mu = 0.05;
  Friction f;
  f.mu = mu;
  f.hertz = hertz;
  auto simulation = spinning_pair<D>(v_n, w, f, 0.01);
  const Outcome o = collide<D>(simulation);
  const double inverse_mass_t = 2.0 + 2.0 * kRadius * kRadius / inertia<D>();
  std::cout << "[sliding] D=" << D << (hertz ? " hertz-mindlin" : "") << " J_n=" << o.normal_impulse
            << " J_t/(mu J_n)=" << o.tangential_impulse / (mu * o.normal_impulse) << " slip "
            << o.slip_before << " -> " << o.slip_after << "\n";
  EXPECT_NEAR(o.normal_impulse, v_n, 1e-3 * v_n);  // elastic normal law: 2 m* v_n
  EXPECT_NEAR(o.tangential_impulse, mu * o.normal_impulse, 1.5e-3 * mu * o.normal_impulse);
  EXPECT_GT(o.slip_after, 0.0);  // it slid throughout
  const double expected_drop = inverse_mass_t * mu * o.normal_impulse;
  EXPECT_NEAR(o.slip_before - o.slip_after, expected_drop, 2e-3 * expected_drop);
}

TEST(Friction, SlidingTangentialImpulseIsMuTimesNormalImpulseSpheres) {
  expect_sliding_impulse<3>(false);
}
TEST(Friction, SlidingTangentialImpulseIsMuTimesNormalImpulseDisks) {
  expect_sliding_impulse<2>(false);
}
// The Coulomb limit does not depend on the normal law: with Hertz-Mindlin the same impulses (the
// elastic Hertzian collision also gives J_n = 2 m* v_n).
TEST(Friction, HertzMindlinSlidingImpulseIsMuTimesNormalImpulseSpheres) {
  expect_sliding_impulse<3>(true);
}
TEST(Friction, HertzMindlinSlidingImpulseIsMuTimesNormalImpulseDisks) {
  expect_sliding_impulse<2>(true);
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

// 5. The dissipation the engine reports (the D column) accounts for the energy a collision
//    loses. Without a boundary doing work, sum_n D_n dt = E_0 - E_end over the collision, with
//    E the kinetic energy (translation and rotation) plus both springs' energy, except for the
//    energy E_open that the tangential spring still holds when the contact opens, which
//    leaves E with the contact and is not in D (docs/friction.md): E_0 - E_end = sum D dt +
//    E_open. With LAMMPS's stretch after a slide, xi' = -(F_t / w + eta_t v_t) / kt, a contact
//    sliding fast with a tangential dashpot (here |eta_t v_t| = 70 mu |F_n|) keeps its
//    dashpot's force in the spring, and E_open is 24 times the collision's loss; without the
//    tangential dashpot it is 1e-5 of it. The leapfrog's energy error is O(dt^2) of the
//    contact's energy, and the dashpots' power is fed the corrected prediction v*_n, not v_n:
//    at dt = t_c / 1000 the balance closes to 2e-3 of the larger of the loss and E_open,
//    sticking and sliding, with and without dashpots.
template <int D>
double dissipation_balance(double dt, bool sliding, double eta = 1.0, double eta_t = 0.5) {
  Friction f;
  f.eta = eta;
  f.eta_t = eta_t;
  f.mu = sliding ? 0.05 : std::numeric_limits<double>::infinity();
  auto simulation = spinning_pair<D>(0.01, sliding ? 0.05 : 0.002, f, dt);
  double initial = 0.0, dissipated = 0.0, last = 0.0, held = 0.0;
  bool touched = false;
  for (Step n = 0; n < 1000000; ++n) {
    const StressSample s = simulation.step_observed(n);
    const double energy = s.kinetic_energy + s.elastic_energy;
    if (n == 0) initial = energy;
    last = energy;
    if (s.contact_number > 0.0) {
      touched = true;
      held = s.elastic_energy;
      dissipated += s.dissipation_rate * dt;
    } else if (touched) {
      break;
    }
  }
  // At the last step in contact the normal spring's energy is ~1e-9 of E_0: E_el is the
  // tangential spring's.
  const double lost = initial - last;
  std::cout << "[dissipation] D=" << D << (sliding ? " sliding" : " sticking") << " dt=" << dt
            << " eta=" << eta << " eta_t=" << eta_t << ": lost " << lost << " of " << initial
            << ", sum D dt " << dissipated << ", E_open " << held << ", relative gap "
            << (dissipated + held - lost) / std::max(lost, held) << "\n";
  return (dissipated + held - lost) / std::max(lost, held);
}

TEST(Friction, DissipationAccountsForTheEnergyLost) {
  const double t_c = M_PI;  // the linear normal law's contact time at k = eta = m = 1
  for (const bool sliding : {true, false}) {
    EXPECT_LT(std::abs(dissipation_balance<3>(t_c / 1000.0, sliding)), 2e-3) << sliding;
  }
  EXPECT_LT(std::abs(dissipation_balance<2>(t_c / 1000.0, true)), 2e-3);
  for (const auto& [eta, eta_t] : {std::pair{0.0, 0.0}, std::pair{1.0, 0.0}, std::pair{0.0, 0.5}}) {
    EXPECT_LT(std::abs(dissipation_balance<3>(t_c / 1000.0, true, eta, eta_t)), 2e-3)
        << eta << " " << eta_t;
  }
}

// 4. Linear and angular momentum through a tilted Lees-Edwards image (gamma = 0.3, at rest), in
//    an oblique collision with spins in every direction, dashpots and a slider (eta = 1,
//    eta_t = 1/2, mu = 0.3). The forces of a pair are opposite, so the total momentum stays
//    zero; the torques are -a_i n x F_t and -a_j n x F_t with a_i + a_j = |r_ij|, so they cancel
//    the moment r_ij x F_t of the pair's forces, and the leapfrog's angular momentum
//    L_{n+1/2} = sum r_{n+1} x m v_{n+1/2} + I w_{n+1/2} (unchanged by the drift, changed by the
//    kick by dt times the total moment) is conserved to round-off: about the centre of mass,
//    L = (m/2) r_ij x (v_i - v_j) + I (w_i + w_j), with r_ij through the image: to 1e-13,
//    against L ~ 0.05.
template <int D>
void expect_momenta_conserved_through_image(const contact::AnyLaw& law) {
  constexpr double side = 6.0, strain = 0.3;
  using Spin = std::array<double, Particles<D>::kSpinComponents>;
  Vec<D> a, b, r;
  a.fill(3.0);
  a[1] = 0.2;
  if constexpr (D == 3) {
    r = {0.35, 0.55, -0.25};
  } else {
    r = {0.35, 0.6};
  }
  for (int d = 0; d < D; ++d) b[d] = a[d] - r[d] - 0.05 * r[d];  // a gap of 5% along r
  b[1] += side;
  b[0] = std::fmod(b[0] + strain * side, side);  // the image one period up, shifted by gamma L_y
  auto particles = testing::grains_at<D>({a, b}, {0.5, 0.5});
  Vec<D> v;
  if constexpr (D == 3) {
    v = {-0.04, -0.06, 0.05};
  } else {
    v = {-0.04, -0.06};
  }
  for (int d = 0; d < D; ++d) {
    particles.velocity[d][0] = v[d];
    particles.velocity[d][1] = -v[d];
  }
  LeesEdwards<D> boundary(
      Box<D>::cube(side), [](double) { return strain; }, [](double) { return 0.0; });
  protocol::Simulation<D> simulation(std::move(particles), std::move(boundary), law, 0.05, 0.3, 1);
  Spin w0, w1;
  if constexpr (D == 3) {
    w0 = {0.3, -0.2, 0.1};
    w1 = {-0.1, 0.25, 0.2};
  } else {
    w0 = {0.3};
    w1 = {-0.2};
  }
  const auto& p = simulation.particles;
  for (std::size_t a_ = 0; a_ < w0.size(); ++a_) {
    simulation.particles.spin[a_][testing::index_of(p, 0)] = w0[a_];
    simulation.particles.spin[a_][testing::index_of(p, 1)] = w1[a_];
  }
  const double inertia = Particles<D>::kInertiaFactor * 0.25;
  const auto angular_momentum = [&] {
    const std::size_t i = testing::index_of(p, 0), j = testing::index_of(p, 1);
    Vec<D> separation, relative;
    for (int d = 0; d < D; ++d) {
      separation[d] = p.position[d][i] - p.position[d][j];
      relative[d] = 0.5 * (p.velocity[d][i] - p.velocity[d][j]);
    }
    separation = simulation.boundary.minimum_image(separation);
    Spin l;
    if constexpr (D == 3) {
      l = {separation[1] * relative[2] - separation[2] * relative[1],
           separation[2] * relative[0] - separation[0] * relative[2],
           separation[0] * relative[1] - separation[1] * relative[0]};
    } else {
      l = {separation[0] * relative[1] - separation[1] * relative[0]};
    }
    for (std::size_t k = 0; k < l.size(); ++k) l[k] += inertia * (p.spin[k][i] + p.spin[k][j]);
    return l;
  };
  const Spin before = angular_momentum();
  Step contact_steps = 0;
  double largest_change = 0.0, largest_spin_change = 0.0;
  // L about the centre of mass uses the minimum image of r_ij, continuous only while the pair
  // is closer than half the box: the loop ends before the separating grains get that far.
  const auto separation_length = [&] {
    Vec<D> r;
    for (int d = 0; d < D; ++d) r[d] = p.position[d][0] - p.position[d][1];
    r = simulation.boundary.minimum_image(r);
    double squared = 0.0;
    for (int d = 0; d < D; ++d) squared += r[d] * r[d];
    return std::sqrt(squared);
  };
  for (Step n = 0; n < 400 && separation_length() < 0.4 * side; ++n) {
    const StressSample sample = simulation.step_observed(n);
    if (sample.contact_number > 0.0) ++contact_steps;
    const Spin now = angular_momentum();
    for (std::size_t k = 0; k < now.size(); ++k) {
      largest_change = std::max(largest_change, std::abs(now[k] - before[k]));
      const double spin_now = p.spin[k][testing::index_of(p, 0)];
      largest_spin_change = std::max(largest_spin_change, std::abs(spin_now - w0[k]));
    }
    for (int d = 0; d < D; ++d) {
      EXPECT_EQ(p.velocity[d][0] + p.velocity[d][1], 0.0) << "step " << n;
    }
  }
  std::cout << "[momenta] D=" << D << " contact " << contact_steps
            << " steps, |dL| <= " << largest_change << ", |dw_0| up to " << largest_spin_change
            << "\n";
  EXPECT_GT(contact_steps, 20);
  EXPECT_GT(largest_spin_change, 1e-2);
  // Round-off: the separation is a difference of positions of size L = 6 (~1e-15 each), and
  // 400 steps add to it; a lever arm of R instead of R - delta/2 would break L by ~1e-3.
  EXPECT_LT(largest_change, 1e-13);
}

const contact::AnyLaw kLinearFriction =
    contact::LinearFriction{contact::spring_dashpot(1.0, 1.0), {2.0 / 7.0, 0.5, 0.3}};
const contact::AnyLaw kHertzMindlin =
    contact::HertzMindlin{contact::hertz(1.0, 1.0), {2.0 / 7.0, 0.5, 0.3}};

TEST(Friction, MomentaConservedThroughTiltedImageSpheres) {
  expect_momenta_conserved_through_image<3>(kLinearFriction);
}
TEST(Friction, MomentaConservedThroughTiltedImageDisks) {
  expect_momenta_conserved_through_image<2>(kLinearFriction);
}
TEST(Friction, HertzMindlinMomentaConservedThroughTiltedImageSpheres) {
  expect_momenta_conserved_through_image<3>(kHertzMindlin);
}
TEST(Friction, HertzMindlinMomentaConservedThroughTiltedImageDisks) {
  expect_momenta_conserved_through_image<2>(kHertzMindlin);
}

}  // namespace
}  // namespace granrheo
