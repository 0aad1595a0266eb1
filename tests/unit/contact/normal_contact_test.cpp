// Contact laws (contact/*.hpp): values, signs, the restitution formula of linear_dashpot.hpp,
// and the Hertzian law's force, energy, stiffness and collision time (hertz_spring.hpp).
//
// Sign convention: magnitudes are along n_ij = r_ij / |r_ij|, r_ij = r_i - r_j, so a positive
// value pushes i away from j (repulsive). The normal velocity v_ij = (v_i - v_j) . n_ij is
// negative while the grains approach.
#include "contact/normal_contact.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <variant>

#include "contact/laws.hpp"
#include "contact/linear_dashpot.hpp"
#include "contact/linear_spring.hpp"

namespace granrheo::contact {
namespace {

// A contact of two grains of radii 0.5 and 0.4 (R* = 2/9) at this overlap and normal velocity.
ContactRecord at(double overlap, double normal_velocity = 0.0) {
  return ContactRecord{overlap, 0.9 - overlap, 0.5, 0.4, normal_velocity};
}

// Paper eq. 1: f_el = k * overlap, U = k overlap^2 / 2 (exact products, so exact equality up to
// one rounding: EXPECT_DOUBLE_EQ).
TEST(LinearSpring, ForceAndEnergy) {
  const LinearSpring spring{2.5};
  EXPECT_DOUBLE_EQ(spring.force(at(0.1)), 0.25);
  EXPECT_GT(spring.force(at(0.1)), 0.0);  // overlapping grains repel
  EXPECT_DOUBLE_EQ(spring.energy(at(0.1)), 0.5 * 2.5 * 0.01);
  EXPECT_EQ(spring.force(at(0.0)), 0.0);
  // The force is the derivative of the energy with respect to the overlap (central difference,
  // exact for a quadratic up to round-off ~1e-16 / 1e-6).
  const double h = 1e-6;
  EXPECT_NEAR((spring.energy(at(0.2 + h)) - spring.energy(at(0.2 - h))) / (2 * h),
              spring.force(at(0.2)), 1e-9);
  EXPECT_EQ(spring.stiffness_scale() * LinearSpring::mode_weight(at(0.2)), 2.5);
  EXPECT_DOUBLE_EQ(LinearSpring{}.k, 1.0);  // reduced units: k = 1 by default
}

// Paper eq. 2: f_dis = -eta v_n: repulsive while approaching (v_n < 0), attractive while the
// grains separate (v_n > 0), which is what removes energy in both halves of a collision.
TEST(LinearDashpot, ForceOpposesTheNormalVelocity) {
  const LinearDashpot dashpot{0.7};
  EXPECT_DOUBLE_EQ(dashpot.force(at(0.1, -0.2)), 0.14);
  EXPECT_GT(dashpot.force(at(0.1, -0.2)), 0.0);
  EXPECT_DOUBLE_EQ(dashpot.force(at(0.1, 0.3)), -0.21);
  EXPECT_EQ(dashpot.force(at(0.1, 0.0)), 0.0);
  EXPECT_DOUBLE_EQ(LinearDashpot{}.eta, 1.0);
}

// NormalContact keeps the two parts apart (the stress splits into S_el and S_dis, paper eq. 7).
TEST(NormalContact, EvaluateSplitsElasticAndDissipative) {
  const SpringDashpot law = spring_dashpot(2.0, 0.5);
  EXPECT_EQ(law.elastic.k, 2.0);
  EXPECT_EQ(law.damping.eta, 0.5);
  const NormalForce approaching = law.evaluate(at(0.05, -0.4));
  EXPECT_DOUBLE_EQ(approaching.elastic, 0.1);
  EXPECT_DOUBLE_EQ(approaching.dissipative, 0.2);  // repulsive while approaching
  const NormalForce separating = law.evaluate(at(0.05, 0.4));
  EXPECT_DOUBLE_EQ(separating.elastic, 0.1);
  EXPECT_DOUBLE_EQ(separating.dissipative, -0.2);
  EXPECT_DOUBLE_EQ(law.energy(at(0.05)), 0.5 * 2.0 * 0.0025);
  EXPECT_EQ(law.without_damping().evaluate(at(0.05, -0.4)).dissipative, 0.0);
  EXPECT_EQ(law.mode_scale().stiffness, 2.0);
  EXPECT_EQ(law.mode_scale().damping, 0.5);
}

// hertz_spring.hpp: f = k sqrt(R* delta) delta, U = (2/5) k sqrt(R*) delta^(5/2), stiffness
// (3/2) k sqrt(R* delta); hertz_dashpot.hpp: f = -eta sqrt(R* delta) v. The derivatives by
// central differences (relative error ~h^2 / delta^2 ~ 1e-8 at delta = 0.01, h = 1e-6).
TEST(Hertz, ForceEnergyStiffnessAndDamping) {
  const HertzDashpotContact law = hertz(2.0, 0.5);
  const double r_star = 0.5 * 0.4 / 0.9;
  EXPECT_NEAR(at(0.01).effective_radius(), r_star, 1e-16);
  const double delta = 0.01;
  const NormalForce f = law.evaluate(at(delta, -0.3));
  EXPECT_NEAR(f.elastic, 2.0 * std::sqrt(r_star * delta) * delta, 1e-15);
  EXPECT_NEAR(f.dissipative, 0.5 * std::sqrt(r_star * delta) * 0.3, 1e-15);  // repulsive
  EXPECT_NEAR(law.energy(at(delta)), 0.4 * 2.0 * std::sqrt(r_star) * std::pow(delta, 2.5), 1e-16);
  const double h = 1e-6;
  const double force_from_energy =
      (law.energy(at(delta + h)) - law.energy(at(delta - h))) / (2 * h);
  EXPECT_NEAR(force_from_energy, f.elastic, 1e-7 * f.elastic);
  // Stiffness and damping: mode_scale() times the one mode weight (contact_record.hpp).
  const double stiffness =
      (law.elastic.force(at(delta + h)) - law.elastic.force(at(delta - h))) / (2 * h);
  const double weight = HertzDashpotContact::mode_weight(at(delta));
  EXPECT_NEAR(stiffness, law.mode_scale().stiffness * weight, 1e-7 * stiffness);
  const double damping =
      -(law.damping.force(at(delta, 0.1)) - law.damping.force(at(delta, -0.1))) / 0.2;
  EXPECT_NEAR(damping, law.mode_scale().damping * weight, 1e-12 * damping);
  EXPECT_EQ(law.evaluate(at(0.0, -0.3)).elastic, 0.0);
  EXPECT_EQ(law.evaluate(at(0.0, -0.3)).dissipative, 0.0);
}

// The Hertzian head-on collision without damping (docs/physics.md): for reduced mass m* and
// approach speed v the overlap obeys m* delta'' = -k sqrt(R*) delta^(3/2), so
//   delta_max = (5 m* v^2 / (4 k sqrt(R*)))^(2/5),   t_c = 2 I delta_max / v,
//   I = int_0^1 (1 - x^(5/2))^(-1/2) dx = (2/5) B(2/5, 1/2) = 1.4716376,
// the energy (1/2) m* delta'^2 + U(delta) being conserved. RK4 of the law's force (h = 1e-4 of
// t_c) reproduces both to 1e-8 relative; the exit speed equals the entry speed.
TEST(Hertz, CollisionTimeAndLargestOverlapMatchHertz) {
  const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  EXPECT_NEAR(integral, 1.4716376, 1e-7);
  const HertzDashpotContact law = hertz(1.0, 0.0);
  const double m_star = 0.5, v = 0.01, r_star = 0.5 * 0.4 / 0.9;
  const double delta_max = std::pow(5.0 * m_star * v * v / (4.0 * std::sqrt(r_star)), 0.4);
  const double t_c = 2.0 * integral * delta_max / v;
  auto acceleration = [&](double d) {
    return d <= 0.0 ? 0.0 : -law.evaluate(at(d)).elastic / m_star;  // Theta(delta)
  };
  const double h = 1e-4 * t_c;
  double delta = 0.0, rate = v, t = 0.0, largest = 0.0;
  while (true) {
    const double k1x = rate, k1v = acceleration(delta);
    const double k2x = rate + 0.5 * h * k1v, k2v = acceleration(delta + 0.5 * h * k1x);
    const double k3x = rate + 0.5 * h * k2v, k3v = acceleration(delta + 0.5 * h * k2x);
    const double k4x = rate + h * k3v, k4v = acceleration(delta + h * k3x);
    const double next = delta + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double next_rate = rate + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (next <= 0.0 && t > 0.0) {
      t += h * delta / (delta - next);  // linear interpolation of the exit within the step
      rate = next_rate;
      break;
    }
    delta = next;
    rate = next_rate;
    t += h;
    largest = std::max(largest, delta);
  }
  EXPECT_NEAR(largest, delta_max, 1e-6 * delta_max);
  EXPECT_NEAR(t, t_c, 1e-5 * t_c);
  EXPECT_NEAR(-rate, v, 1e-6 * v);  // elastic: the speed comes back
}

// tangential.hpp: F_t = -w (kt xi + eta_t v_t) while |F_t| <= mu |F_n|, else cut to mu |F_n|
// along itself with xi' = -(F_t / w + eta_t v_t) / kt; w = 1 for linear-friction and
// sqrt(R* delta) for Hertz-Mindlin (LAMMPS's hertz/history), F_n the whole normal force.
TEST(ContactLaws, TangentialForceOfBothFrictionalLaws) {
  const double delta = 0.01, r_star = 0.5 * 0.4 / 0.9;
  const ContactRecord c = at(delta, -0.3);
  for (const bool hertzian : {false, true}) {
    const CoulombSpringDashpot tangential{0.3, 0.2, 0.5};
    const double w = hertzian ? std::sqrt(r_star * delta) : 1.0;
    const SpringDashpot linear = spring_dashpot(1.0, 1.0);
    const HertzDashpotContact hertz_law = hertz(1.0, 1.0);
    const NormalForce normal = hertzian ? hertz_law.evaluate(c) : linear.evaluate(c);
    TangentialRecord<3> t;
    t.normal_force = normal.elastic + normal.dissipative;
    t.velocity = {0.0, 0.02, 0.0};
    // Sticking: the trial force is below the limit.
    t.stretch = {0.0, 0.001, -0.002};
    const TangentialForce<3> stick =
        hertzian ? HertzMindlin{hertz_law, tangential}.evaluate_tangential<3>(c, t)
                 : LinearFriction{linear, tangential}.evaluate_tangential<3>(c, t);
    EXPECT_FALSE(stick.sliding);
    for (int d = 0; d < 3; ++d) {
      EXPECT_NEAR(stick.elastic[d], -w * 0.3 * t.stretch[d], 1e-16);
      EXPECT_NEAR(stick.dissipative[d], -w * 0.2 * t.velocity[d], 1e-16);
      EXPECT_EQ(stick.stretch[d], t.stretch[d]);
    }
    // Sliding: a stretch far beyond the limit.
    t.stretch = {0.0, 1.0, -2.0};
    const TangentialForce<3> slide =
        hertzian ? HertzMindlin{hertz_law, tangential}.evaluate_tangential<3>(c, t)
                 : LinearFriction{linear, tangential}.evaluate_tangential<3>(c, t);
    EXPECT_TRUE(slide.sliding);
    double magnitude = 0.0;
    for (int d = 0; d < 3; ++d) {
      const double total = slide.elastic[d] + slide.dissipative[d];
      magnitude += total * total;
      EXPECT_NEAR(slide.stretch[d], -(slide.elastic[d] / w) / 0.3, 1e-12);
    }
    EXPECT_NEAR(std::sqrt(magnitude), 0.5 * std::abs(t.normal_force), 1e-15);
  }
}

TEST(ContactLaws, NamesMakeTheirLaws) {
  for (const char* name : kContactLawNames) EXPECT_EQ(law_name(make_law(name, {})), name);
  EXPECT_TRUE(std::holds_alternative<SpringDashpot>(make_law("linear", {})));
  EXPECT_TRUE(std::holds_alternative<HertzDashpotContact>(make_law("hertz", {})));
  EXPECT_TRUE(std::holds_alternative<LinearFriction>(make_law("linear-friction", {})));
  EXPECT_TRUE(std::holds_alternative<HertzMindlin>(make_law("hertz-mindlin", {})));
  EXPECT_THROW(make_law("hooke", {}), std::invalid_argument);
}

// linear_dashpot.hpp states e = exp(-pi eta / sqrt(2 m k - eta^2)) for two grains of mass m
// (reduced mass m/2), = exp(-pi) at m = k = eta = 1. Checked two ways:
//  1. the formula itself at m = k = eta = 1 (2 - 1 = 1 under the root);
//  2. the collision ODE built from the law, (m/2) delta'' = -[f_el(delta) + f_dis(-delta')]
//     for the overlap delta (v_n = -delta'), from delta = 0, delta' = 1 until delta = 0 again,
//     integrated with RK4 (h = 1e-4, local error ~h^5) and the exit time found by Newton on the
//     last step: e = -delta'(exit). Agreement to 1e-9 relative.
double restitution_formula(double m, double k, double eta) {
  return std::exp(-std::numbers::pi * eta / std::sqrt(2.0 * m * k - eta * eta));
}

struct State {
  double overlap, rate;  // delta and d delta / dt
};

State rk4(const SpringDashpot& law, double m, State s, double h) {
  auto derivative = [&](State x) {
    const NormalForce f = law.evaluate(at(x.overlap, -x.rate));
    return State{x.rate, -(f.elastic + f.dissipative) / (0.5 * m)};
  };
  auto add = [](State a, State b, double c) {
    return State{a.overlap + c * b.overlap, a.rate + c * b.rate};
  };
  const State k1 = derivative(s);
  const State k2 = derivative(add(s, k1, h / 2));
  const State k3 = derivative(add(s, k2, h / 2));
  const State k4 = derivative(add(s, k3, h));
  return {s.overlap + h / 6 * (k1.overlap + 2 * k2.overlap + 2 * k3.overlap + k4.overlap),
          s.rate + h / 6 * (k1.rate + 2 * k2.rate + 2 * k3.rate + k4.rate)};
}

double restitution_by_integration(double m, double k, double eta) {
  const SpringDashpot law = spring_dashpot(k, eta);
  const double h = 1e-4;
  State s{0.0, 1.0};
  State next = rk4(law, m, s, h);
  while (next.overlap > 0.0) {
    s = next;
    next = rk4(law, m, s, h);
  }
  double tau = h;  // exit within (0, h] of s
  for (int iteration = 0; iteration < 20; ++iteration) {
    const State x = rk4(law, m, s, tau);
    tau -= x.overlap / x.rate;
  }
  return -rk4(law, m, s, tau).rate;
}

TEST(LinearDashpot, RestitutionFormulaMatchesTheCollision) {
  EXPECT_DOUBLE_EQ(restitution_formula(1.0, 1.0, 1.0), std::exp(-std::numbers::pi));
  EXPECT_NEAR(std::exp(-std::numbers::pi), 0.0432139, 1e-7);  // the value quoted in the docs
  const std::array<std::array<double, 3>, 3> cases{
      {{1.0, 1.0, 1.0}, {1.0, 1.0, 0.3}, {2.0, 3.0, 1.5}}};
  for (const auto& [m, k, eta] : cases) {
    const double expected = restitution_formula(m, k, eta);
    EXPECT_NEAR(restitution_by_integration(m, k, eta), expected, 1e-9 * expected)
        << m << " " << k << " " << eta;
  }
}

}  // namespace
}  // namespace granrheo::contact
