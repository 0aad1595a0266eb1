// The Hertzian law through the engine (contact/hertz_spring.hpp, hertz_dashpot.hpp).
//
// 1. A head-on collision of two spheres (radii 0.5 and 0.4, mass 1 each: m* = 1/2,
//    R* = 2/9) at approach speed v without damping against Hertz's solution (docs/physics.md):
//      delta_max = (5 m* v^2 / (4 k sqrt(R*)))^(2/5),   t_c = 2 I delta_max / v,
//      I = (2/5) B(2/5, 1/2) = 1.4716,
//    and the speed comes back whole. The engine's leapfrog is second order: at dt = t_c / 800
//    the contact duration (counted in steps with an overlap, so within one step) and the
//    largest overlap (sampled at the steps) agree to 0.3%, the exit speed to 1e-5.
// 2. With the dashpot the kinetic energy the collision loses, (1/2) m* v^2 (1 - e^2), is what the
//    dashpot dissipated, the time integral of its power eta sqrt(R* delta) v_n^2 as the engine
//    reports it (StressSample::dissipation_rate, trapezoid over the steps): the energy balance
//    of the collision, to 1e-4 at dt = t_c / 800. Unlike the linear law's, the restitution then
//    depends on the impact speed (the damping grows with delta^(1/2), as in Kuwabara & Kono's
//    viscoelastic Hertz contact, J. Appl. Phys. 26, 1230 (1987)): it falls as the speed rises.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "contact/laws.hpp"
#include "protocol/simulation.hpp"
#include "support.hpp"

namespace granrheo {
namespace {

struct Collision {
  double duration = 0.0;         // steps with an overlap, times dt
  double largest_overlap = 0.0;  // at the steps
  double restitution = 0.0;      // separation speed / approach speed
  double dissipated = 0.0;       // trapezoid of the engine's dissipation rate over the steps
};

Collision collide(double speed, double eta, double dt) {
  const double gap = 0.05;
  auto particles = testing::grains_at<3>({{4.0, 5.0, 5.0}, {4.9 + gap, 5.0, 5.0}}, {0.5, 0.4});
  particles.velocity[0][0] = 0.5 * speed;
  particles.velocity[0][1] = -0.5 * speed;
  protocol::Simulation<3> simulation(std::move(particles),
                                     LeesEdwards<3>::periodic(Box<3>::cube(10.0)),
                                     contact::hertz(1.0, eta), dt, 0.3, 1);
  Collision collision;
  Step in_contact = 0;
  bool touched = false;
  double previous_rate = 0.0;
  for (Step n = 0; n < 200000; ++n) {
    const double rate = simulation.step_observed(n).dissipation_rate;
    collision.dissipated += 0.5 * dt * (previous_rate + rate);
    previous_rate = rate;
    const auto& p = simulation.particles;
    const std::size_t a = testing::index_of(p, 0);
    const std::size_t b = testing::index_of(p, 1);
    const double overlap = 0.9 - (p.position[0][b] - p.position[0][a]);
    if (overlap > 0.0) {
      touched = true;
      ++in_contact;
      collision.largest_overlap = std::max(collision.largest_overlap, overlap);
    } else if (touched) {
      collision.restitution = (p.velocity[0][b] - p.velocity[0][a]) / speed;
      break;
    }
  }
  collision.duration = static_cast<double>(in_contact) * dt;
  return collision;
}

TEST(HertzCollision, DurationAndLargestOverlapMatchHertz) {
  const double speed = 0.01, m_star = 0.5, r_star = 0.5 * 0.4 / 0.9;
  const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  const double delta_max = std::pow(5.0 * m_star * speed * speed / (4.0 * std::sqrt(r_star)), 0.4);
  const double t_c = 2.0 * integral * delta_max / speed;
  const Collision c = collide(speed, 0.0, t_c / 800.0);
  EXPECT_NEAR(c.duration, t_c, 3e-3 * t_c);
  EXPECT_NEAR(c.largest_overlap, delta_max, 3e-3 * delta_max);
  EXPECT_NEAR(c.restitution, 1.0, 1e-5);
}

TEST(HertzCollision, DashpotDissipatesTheLostKineticEnergy) {
  const double m_star = 0.5;
  std::vector<double> restitution;
  for (const double speed : {0.01, 0.1}) {
    const double r_star = 0.5 * 0.4 / 0.9;
    const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
    const double t_c = 2.0 * integral *
                       std::pow(5.0 * m_star * speed * speed / (4.0 * std::sqrt(r_star)), 0.4) /
                       speed;
    const Collision c = collide(speed, 0.5, t_c / 800.0);
    const double lost = 0.5 * m_star * speed * speed * (1.0 - c.restitution * c.restitution);
    std::cout << "[hertz] v = " << speed << ": e = " << c.restitution << ", lost " << lost
              << ", dissipated " << c.dissipated << "\n";
    EXPECT_GT(c.restitution, 0.0);
    EXPECT_LT(c.restitution, 1.0);
    EXPECT_NEAR(c.dissipated, lost, 1e-4 * lost);
    restitution.push_back(c.restitution);
  }
  EXPECT_GT(restitution[0], restitution[1]);  // a faster impact loses a larger share
}

}  // namespace
}  // namespace granrheo
