// A contact across the sheared boundary acts exactly like the same contact inside the box.
//
// Grain A sits just above y = 0 and grain B just below y = L_y, at the x that puts B's image
// one period down, r_B - (gamma L_y, L_y, 0), at r_A - dr: the pair is in contact through the
// Lees-Edwards boundary, with separation r_AB = dr. The twin pair A', B' = A' - dr sits in the
// middle of the box. SLLOD is written in peculiar velocities, and the full relative velocity of
// a pair is (v_A - v_B) + gamma_dot r_AB,y e_x (the image of B one period down streams
// gamma_dot L_y slower than B, and r_AB,y = y_A - y_B + L_y = dr_y), so giving the twins the
// same peculiar velocities gives them the same full relative velocity. Then, from the contact
// law (paper eqs. 1-2) with n = dr / |dr|,
//   f = [k (sigma_AB - |dr|) - eta v_n] n,  v_n = [(v_A - v_B) + gamma_dot dr_y e_x] . n
//   a_A = f / m - gamma_dot v_A,y e_x,  a_B = -f / m - gamma_dot v_B,y e_x   (SLLOD, paper eq. 4)
//   S_el = -dr_x f_el,y / V, S_dis = -dr_x f_dis,y / V, P = (f . dr + sum m |v|^2) / (d V)
// for both pairs. An engine that took y_A - y_B without the period would add gamma_dot L_y to
// the dashpot velocity, one that missed the image offset would miss the contact.
// The strain is gamma(t) = gamma_0 + gamma_dot t with gamma_0 = 0.3 and 1.9 (any accumulated
// strain must work, also gamma > 1 where the offset wraps modulo L_x).
//
// Beyond the first step, both pairs are run through the whole collision (the strain grows by
// 0.8, so the neighbor list is rebuilt several times, and A crosses y = 0, which the rebuild
// maps to y < L_y with x shifted by the image offset): the peculiar velocities of the twins
// stay equal and so does the minimum-image separation, to round-off.
//
// Single-step quantities are compared with a relative tolerance of 1e-12 (round-off in
// positions of size ~L), the trajectories with 1e-9 (round-off accumulated over 400 steps).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "protocol/simulation.hpp"
#include "support.hpp"

namespace granrheo {
namespace {

constexpr double kSide = 6.0;
constexpr double kRate = 0.2;
constexpr double kImageDt = 0.01;

template <int D>
struct PairSetup {
  Vec<D> a_position;
  Vec<D> separation;  // dr = r_A - r_B (through the boundary for the boundary pair)
  Vec<D> a_velocity, b_velocity;
  double a_radius = 0.5, b_radius = 0.4;
};

template <int D>
PairSetup<D> setup() {
  PairSetup<D> s;
  if constexpr (D == 3) {
    s.separation = {0.35, 0.55, -0.25};
    s.a_velocity = {0.05, -0.1, 0.02};
    s.b_velocity = {-0.03, 0.1, 0.0};
  } else {
    s.separation = {0.35, 0.6};
    s.a_velocity = {0.05, -0.1};
    s.b_velocity = {-0.03, 0.1};
  }
  s.a_position.fill(3.0);
  s.a_position[0] = 2.0;
  return s;
}

template <int D>
protocol::Simulation<D> make_simulation(const PairSetup<D>& s, double gamma0, bool across,
                                        const contact::AnyLaw& law = contact::spring_dashpot(1.0,
                                                                                             1.0)) {
  Vec<D> a = s.a_position;
  Vec<D> b;
  if (across) {
    a[1] = 0.2;
    for (int d = 0; d < D; ++d) b[d] = a[d] - s.separation[d];
    b[1] += kSide;
    // The image one period up is displaced by gamma L_y along x.
    b[0] = std::fmod(b[0] + gamma0 * kSide, kSide);
  } else {
    for (int d = 0; d < D; ++d) b[d] = a[d] - s.separation[d];
  }
  auto particles = testing::grains_at<D>({a, b}, {s.a_radius, s.b_radius});
  for (int d = 0; d < D; ++d) {
    particles.velocity[d][0] = s.a_velocity[d];
    particles.velocity[d][1] = s.b_velocity[d];
  }
  LeesEdwards<D> boundary(
      Box<D>::cube(kSide), [gamma0](double t) { return gamma0 + kRate * t; },
      [](double) { return kRate; });
  // No velocity correction: the first force evaluation sees exactly the velocities set here.
  return protocol::Simulation<D>(std::move(particles), std::move(boundary), law, kImageDt, 0.3, 0);
}

template <int D>
Vec<D> acceleration_of(const Particles<D>& p, std::uint32_t id) {
  const std::size_t i = testing::index_of(p, id);
  Vec<D> a;
  for (int d = 0; d < D; ++d) a[d] = p.acceleration[d][i];
  return a;
}

template <int D>
Vec<D> velocity_of(const Particles<D>& p, std::uint32_t id) {
  return p.velocity_of(testing::index_of(p, id));
}

void expect_close(double actual, double expected, double relative, double scale) {
  EXPECT_NEAR(actual, expected, relative * scale);
}

template <int D>
void expect_same_contact(double gamma0) {
  const PairSetup<D> s = setup<D>();
  auto across = make_simulation<D>(s, gamma0, true);
  auto inside = make_simulation<D>(s, gamma0, false);
  const StressSample sa = across.step_observed(0);
  const StressSample si = inside.step_observed(0);

  // The contact law by hand.
  const double distance = norm<D>(s.separation);
  Vec<D> normal;
  for (int d = 0; d < D; ++d) normal[d] = s.separation[d] / distance;
  double normal_velocity = kRate * s.separation[1] * normal[0];
  for (int d = 0; d < D; ++d) normal_velocity += (s.a_velocity[d] - s.b_velocity[d]) * normal[d];
  const double elastic = 1.0 * (s.a_radius + s.b_radius - distance);
  const double dissipative = -1.0 * normal_velocity;
  ASSERT_GT(elastic, 0.1);
  ASSERT_GT(std::abs(dissipative), 0.05);
  const double volume = std::pow(kSide, D);
  const double stress_scale = elastic * distance / volume;
  const double expected_el = -s.separation[0] * elastic * normal[1] / volume;
  const double expected_dis = -s.separation[0] * dissipative * normal[1] / volume;

  for (const StressSample* sample : {&sa, &si}) {
    expect_close(sample->shear_stress_elastic, expected_el, 1e-12, stress_scale);
    expect_close(sample->shear_stress_dissipative, expected_dis, 1e-12, stress_scale);
    EXPECT_DOUBLE_EQ(sample->contact_number, 1.0);  // one contact, two grains
    expect_close(sample->elastic_energy, 0.5 * elastic * elastic, 1e-12, elastic * elastic);
  }
  // Everything else, including the kinetic parts, equal between the twins.
  expect_close(sa.shear_stress, si.shear_stress, 1e-12, stress_scale);
  expect_close(sa.shear_stress_kinetic, si.shear_stress_kinetic, 1e-12, stress_scale);
  expect_close(sa.pressure, si.pressure, 1e-12, stress_scale);
  const double virial = (elastic + dissipative) * distance;
  expect_close(si.pressure - 2.0 * si.kinetic_energy / (D * volume), virial / (D * volume), 1e-12,
               stress_scale);

  for (std::uint32_t id : {0u, 1u}) {
    const Vec<D> a_across = acceleration_of(across.particles, id);
    const Vec<D> a_inside = acceleration_of(inside.particles, id);
    const Vec<D>& v = id == 0 ? s.a_velocity : s.b_velocity;
    const double sign = id == 0 ? 1.0 : -1.0;
    for (int d = 0; d < D; ++d) {
      double expected = sign * (elastic + dissipative) * normal[d];
      if (d == 0) expected -= kRate * v[1];
      expect_close(a_across[d], expected, 1e-12, elastic);
      expect_close(a_inside[d], expected, 1e-12, elastic);
    }
  }

  // The whole collision: 400 steps, the strain grows by 0.8.
  for (Step n = 1; n < 400; ++n) {
    across.step(n);
    inside.step(n);
  }
  EXPECT_GT(across.list.builds(), 1);
  const auto& p_across = across.particles;
  const auto& p_inside = inside.particles;
  const auto separation = [](const protocol::Simulation<D>& simulation) {
    const auto& p = simulation.particles;
    Vec<D> r;
    for (int d = 0; d < D; ++d) {
      r[d] = p.position[d][testing::index_of(p, 0)] - p.position[d][testing::index_of(p, 1)];
    }
    return simulation.boundary.minimum_image(r);
  };
  const Vec<D> ra = separation(across);
  const Vec<D> ri = separation(inside);
  for (int d = 0; d < D; ++d) {
    EXPECT_NEAR(ra[d], ri[d], 1e-9);
    for (std::uint32_t id : {0u, 1u}) {
      EXPECT_NEAR(velocity_of(p_across, id)[d], velocity_of(p_inside, id)[d], 1e-9);
    }
  }
  // The grains separated again (the collision is over) and they moved far: the collision changed
  // the velocities by much more than the tolerance.
  EXPECT_GT(norm<D>(ra), s.a_radius + s.b_radius);
  EXPECT_GT(p_across.position[1][testing::index_of(p_across, 0)], 0.5 * kSide);  // A crossed
  std::cout << "[image] D=" << D << " gamma0=" << gamma0 << " builds=" << across.list.builds()
            << " y_A=" << p_across.position[1][testing::index_of(p_across, 0)]
            << " y_B=" << p_across.position[1][testing::index_of(p_across, 1)]
            << " |r|=" << norm<D>(ra) << " dv_A,y=" << velocity_of(p_across, 0)[1] - s.a_velocity[1]
            << "\n";
  EXPECT_GT(std::abs(velocity_of(p_across, 0)[1] - s.a_velocity[1]), 1e-2);
}

// The plainest image: in a periodic box, grains at 0.2 and L - 0.1 along one axis are 0.3 apart
// through the face, an overlap of 0.7 for unit diameters: the force is k * 0.7 along that axis,
// +0.7 on the grain at 0.2 (r = r_0 - r_1 points away from the image of grain 1).
template <int D>
void expect_periodic_contact_through_each_face() {
  for (int axis = 0; axis < D; ++axis) {
    Vec<D> a, b;
    a.fill(3.0);
    b.fill(3.0);
    a[axis] = 0.2;
    b[axis] = kSide - 0.1;
    auto particles = testing::grains_at<D>({a, b}, {0.5, 0.5});
    protocol::Simulation<D> simulation(std::move(particles),
                                       LeesEdwards<D>::periodic(Box<D>::cube(kSide)),
                                       contact::spring_dashpot(1.0, 1.0), kImageDt, 0.3, 0);
    const StressSample sample = simulation.step_observed(0);
    EXPECT_DOUBLE_EQ(sample.contact_number, 1.0) << "axis " << axis;
    const Vec<D> force = acceleration_of(simulation.particles, 0);
    for (int d = 0; d < D; ++d) {
      EXPECT_NEAR(force[d], d == axis ? 0.7 : 0.0, 1e-12) << "axis " << axis << ", component " << d;
    }
  }
}

// A frictional contact across the boundary: the twins also spin alike, and their contact
// points slip by the same full relative velocity, so the tangential force, the torques and the
// stretch kept across the rebuilds (and their wraps) are the same for both pairs. An
// engine that left the streaming difference gamma_dot L_y out of the slip, or lost the stretch
// at a rebuild or a wrap, would part the twins.
template <int D>
void expect_same_frictional_collision(double gamma0) {
  const PairSetup<D> s = setup<D>();
  const contact::AnyLaw law =
      contact::LinearFriction{contact::spring_dashpot(1.0, 1.0), {2.0 / 7.0, 0.5, 0.3}};
  auto across = make_simulation<D>(s, gamma0, true, law);
  auto inside = make_simulation<D>(s, gamma0, false, law);
  for (auto* simulation : {&across, &inside}) {
    auto& p = simulation->particles;
    for (int a = 0; a < Particles<D>::kSpinComponents; ++a) {
      p.spin[a][testing::index_of(p, 0)] = 0.2 - 0.1 * a;
      p.spin[a][testing::index_of(p, 1)] = -0.1 + 0.15 * a;
    }
  }
  // The first step by hand (no velocity correction: it sees the velocities and spins set here;
  // no stretch yet): v_c = (v_A - v_B) + gamma_dot dr_y e_x - (a_A w_A + a_B w_B) x n, with
  // a = R - delta/2, F = (k delta - eta v_n) n - eta_t v_t, unless |F_t| > mu |F_n|.
  {
    const double distance = norm<D>(s.separation);
    const double overlap = s.a_radius + s.b_radius - distance;
    Vec<D> n, vc;
    for (int d = 0; d < D; ++d) n[d] = s.separation[d] / distance;
    const double arm_a = s.a_radius - 0.5 * overlap, arm_b = s.b_radius - 0.5 * overlap;
    std::array<double, 3> w{}, n3{};  // a_A w_A + a_B w_B and n, as 3-vectors
    for (int a = 0; a < Particles<D>::kSpinComponents; ++a) {
      const int axis = D == 2 ? 2 : a;
      w[axis] = arm_a * (0.2 - 0.1 * a) + arm_b * (-0.1 + 0.15 * a);
    }
    for (int d = 0; d < D; ++d) n3[d] = n[d];
    const std::array<double, 3> w_cross_n = {
        w[1] * n3[2] - w[2] * n3[1], w[2] * n3[0] - w[0] * n3[2], w[0] * n3[1] - w[1] * n3[0]};
    for (int d = 0; d < D; ++d) vc[d] = s.a_velocity[d] - s.b_velocity[d] - w_cross_n[d];
    vc[0] += kRate * s.separation[1];
    const double v_n = dot<D>(vc, n);
    const double f_n = overlap - v_n;
    Vec<D> f_t;
    for (int d = 0; d < D; ++d) f_t[d] = -0.5 * (vc[d] - v_n * n[d]);
    const double f_t_size = norm<D>(f_t);
    ASSERT_GT(f_t_size, 0.01);
    if (f_t_size > 0.3 * std::abs(f_n)) {
      for (int d = 0; d < D; ++d) f_t[d] *= 0.3 * std::abs(f_n) / f_t_size;
    }
    across.step(0);
    inside.step(0);
    for (const auto* simulation : {&across, &inside}) {
      const Vec<D> acceleration = acceleration_of(simulation->particles, 0);
      for (int d = 0; d < D; ++d) {
        double expected = f_n * n[d] + f_t[d];
        if (d == 0) expected -= kRate * s.a_velocity[1];
        EXPECT_NEAR(acceleration[d], expected, 1e-12) << "component " << d;
      }
    }
  }
  double largest_torque = 0.0;
  std::int64_t builds_in_contact = 0;
  for (Step n = 1; n < 400; ++n) {
    const std::int64_t builds = across.list.builds();
    const StressSample sample = across.step_observed(n);
    inside.step(n);
    if (sample.contact_number > 0.0) builds_in_contact += across.list.builds() - builds;
    const auto& p = across.particles;
    for (int a = 0; a < Particles<D>::kSpinComponents; ++a) {
      largest_torque =
          std::max(largest_torque, std::abs(p.spin_acceleration[a][testing::index_of(p, 0)]));
    }
  }
  EXPECT_GE(builds_in_contact, 1);  // the stretch was carried across a rebuild
  EXPECT_GT(largest_torque, 1e-2);
  const auto& pa = across.particles;
  const auto& pi = inside.particles;
  for (std::uint32_t id : {0u, 1u}) {
    for (int d = 0; d < D; ++d) {
      EXPECT_NEAR(velocity_of(pa, id)[d], velocity_of(pi, id)[d], 1e-9);
    }
    for (int a = 0; a < Particles<D>::kSpinComponents; ++a) {
      EXPECT_NEAR(pa.spin[a][testing::index_of(pa, id)], pi.spin[a][testing::index_of(pi, id)],
                  1e-9);
    }
  }
}

TEST(LeesEdwardsImage, FrictionalContactAcrossBoundaryIn3D) {
  expect_same_frictional_collision<3>(0.3);
  expect_same_frictional_collision<3>(1.9);
}

TEST(LeesEdwardsImage, FrictionalContactAcrossBoundaryIn2D) {
  expect_same_frictional_collision<2>(0.3);
  expect_same_frictional_collision<2>(1.9);
}

TEST(PeriodicImage, ContactThroughEachFaceIn3D) { expect_periodic_contact_through_each_face<3>(); }

TEST(PeriodicImage, ContactThroughEachFaceIn2D) { expect_periodic_contact_through_each_face<2>(); }

TEST(LeesEdwardsImage, ContactAcrossBoundaryAtStrain03In3D) { expect_same_contact<3>(0.3); }

TEST(LeesEdwardsImage, ContactAcrossBoundaryAtStrain19In3D) { expect_same_contact<3>(1.9); }

TEST(LeesEdwardsImage, ContactAcrossBoundaryAtStrain03In2D) { expect_same_contact<2>(0.3); }

TEST(LeesEdwardsImage, ContactAcrossBoundaryAtStrain19In2D) { expect_same_contact<2>(1.9); }

}  // namespace
}  // namespace granrheo
