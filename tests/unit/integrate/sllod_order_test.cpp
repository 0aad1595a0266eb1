// SllodLeapfrog is second order in dt with the velocity predictor alone (velocity_corrections =
// 0) and with one fixed-point correction (1), as integrate/sllod_leapfrog.hpp states.
//
// The system must be smooth for an order test: the dashpot force jumps at contact onset (from
// 0 to -eta v_n), and one such event per step interval costs O(dt), so no contact may open or
// close. A compressed triangular crystal does that: nearest neighbours at a = 0.95 (overlap
// 0.05 for unit diameters), next-nearest at sqrt(3) a = 1.65, far from contact. Grains get
// random velocities of 0.01 (displacements ~0.01, well inside the overlap) and the box a small
// oscillatory shear (gamma0 = 0.02, omega = 0.3), so the SLLOD term and the affine drift enter.
//
// The state at t = 0 is (r0, v0). Leapfrog starts from v_{-1/2} and a_{-1}; setting
// v_{-1/2} = v0 - (dt/2) a(0) and a_{-1} = a(0) makes the predicted v*_0 equal v0 (setting
// v_{-1/2} = v0 would be an O(dt) error of the start, not of the scheme).
//
// With e(dt) = max_i |r_i(T; dt) - r_i(T; dt/32)| at T = 20, a second-order scheme has
// e(dt) / e(dt/2) = 4 (up to O(dt) corrections of the ratio); a first-order one (the dashpot
// fed the half-step velocity) would give 2. The test asks for a ratio in [3.3, 4.7] for
// dt = 0.1 -> 0.05 and 0.05 -> 0.025.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <iostream>
#include <vector>

#include "../../physics/support.hpp"
#include "core/strain_protocol.hpp"
#include "protocol/simulation.hpp"

namespace granrheo {
namespace {

constexpr int kColumns = 8, kRows = 8;
constexpr double kSpacing = 0.95;
constexpr double kEndTime = 20.0;

Box<2> crystal_box() {
  Box<2> box;
  box.length = {kColumns * kSpacing, kRows * kSpacing * std::sqrt(3.0) / 2.0};
  return box;
}

// Final positions indexed by grain id.
std::vector<Vec<2>> run(double dt, int corrections) {
  std::vector<Vec<2>> positions;
  std::vector<double> radii;
  const double row_height = kSpacing * std::sqrt(3.0) / 2.0;
  for (int row = 0; row < kRows; ++row) {
    for (int column = 0; column < kColumns; ++column) {
      positions.push_back({(column + 0.5 * (row % 2) + 0.25) * kSpacing, (row + 0.5) * row_height});
      radii.push_back(0.5);
    }
  }
  auto particles = testing::grains_at<2>(positions, radii);
  testing::randomize_velocities(particles, 0.01, 17);  // indexed by creation order = id here
  std::array<std::vector<double>, 2> initial_velocity = particles.velocity;

  const StrainProtocol strain = StrainProtocol::oscillatory(0.02, 0.3);
  LeesEdwards<2> boundary(
      crystal_box(), [strain](double t) { return strain.strain(t); },
      [strain](double t) { return strain.strain_rate(t); });
  const auto law = contact::spring_dashpot(1.0, 0.3);
  protocol::Simulation<2> simulation(std::move(particles), std::move(boundary), law, dt, 0.3,
                                     corrections);
  auto& p = simulation.particles;  // reordered by the build; velocities travelled along
  for (int d = 0; d < 2; ++d) {
    for (std::size_t i = 0; i < p.size(); ++i) initial_velocity[d][i] = p.velocity[d][i];
  }
  // a(0) = F(r0, v0) / m - gamma_dot(0) v0_y e_x, and gamma_dot(0) = 0 for this protocol.
  ConstArrays<2> v0{initial_velocity[0].data(), initial_velocity[1].data()};
  MutableArrays<2> a0{p.acceleration[0].data(), p.acceleration[1].data()};
  compute_contact_forces<false>(p, v0, simulation.list, 0.0, law, a0, nullptr);
  for (int d = 0; d < 2; ++d) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.velocity[d][i] = initial_velocity[d][i] - 0.5 * dt * p.acceleration[d][i];
    }
  }
  const Step steps = static_cast<Step>(std::llround(kEndTime / dt));
  for (Step n = 0; n < steps; ++n) simulation.step(n);

  // The contact network did not change (the smoothness the test relies on): 6 per grain.
  simulation.boundary.set_time(time_at(steps, dt));
  EXPECT_DOUBLE_EQ(testing::observe_static<2>(p, simulation.boundary, law).stress.contact_number,
                   6.0);
  std::vector<Vec<2>> by_id(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) by_id[p.id[i]] = p.position_of(i);
  return by_id;
}

double max_error(const std::vector<Vec<2>>& a, const std::vector<Vec<2>>& b) {
  const auto boundary = LeesEdwards<2>::periodic(crystal_box());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    // Positions may sit in different periodic images; the strain at the end is the same.
    const Vec<2> r = boundary.minimum_image({a[i][0] - b[i][0], a[i][1] - b[i][1]});
    worst = std::max(worst, norm<2>(r));
  }
  return worst;
}

void expect_second_order(int corrections) {
  const double dt = 0.1;
  const auto reference = run(dt / 32.0, corrections);
  const double e1 = max_error(run(dt, corrections), reference);
  const double e2 = max_error(run(dt / 2.0, corrections), reference);
  const double e4 = max_error(run(dt / 4.0, corrections), reference);
  std::cout << "[sllod order] corrections=" << corrections << " e(0.1)=" << e1 << " e(0.05)=" << e2
            << " e(0.025)=" << e4 << " ratios " << e1 / e2 << " " << e2 / e4 << "\n";
  EXPECT_GT(e4, 1e-12);  // the errors are far above round-off, so the ratios mean something
  EXPECT_GT(e1 / e2, 3.3);
  EXPECT_LT(e1 / e2, 4.7);
  EXPECT_GT(e2 / e4, 3.3);
  EXPECT_LT(e2 / e4, 4.7);
}

TEST(SllodLeapfrog, SecondOrderWithPredictorOnly) { expect_second_order(0); }
TEST(SllodLeapfrog, SecondOrderWithOneCorrection) { expect_second_order(1); }

}  // namespace
}  // namespace granrheo
