// Pressure and shear modulus of compressed monodisperse crystals against lattice sums.
//
// All grains have diameter sigma = 1 and nearest-neighbor distance r < 1, so every bond carries
// the elastic force F = k (1 - r); next-nearest neighbors (r sqrt(2) in fcc, r sqrt(3) in the
// triangular lattice) are beyond sigma + skin. Velocities and strain rate are zero, so the
// dashpot force vanishes: S_dis = 0 and S = S_el (velocity_corrections = 0, so the force loop
// sees exactly v = 0).
//
// Pressure (observe/stress.hpp): P = (1/(d V)) sum_bonds r . f = (1/d) n (b r F) with b bonds
// per grain (half the coordination number):
//   3D fcc, 12 neighbors, b = 6, n = 4 / a^3 = sqrt(2) / r^3 (a = r sqrt(2)):  P = 2 n r F
//   2D triangular, 6 neighbors, b = 3, n = 2 / (sqrt(3) r^2):                 P = 3/2 n r F
//
// Shear stress under an affine simple shear x -> x + gamma y (grains displaced, Lees-Edwards
// boundary at the same constant strain): S = -(1/V) sum_bonds r_x f_y with
// f = k (sigma - |r|) r / |r|. With r_x -> r_x + gamma r_y and d|r|/dgamma = r_x r_y / |r|,
//   d(r_x f_y)/dgamma = F r_y^2 / r - k r_x^2 r_y^2 / r^2 - F r_x^2 r_y^2 / r^3,
// so, at gamma = 0 where every sum of r_x r_y vanishes by symmetry,
//   dS/dgamma = (1/V) sum_bonds [k r_x^2 r_y^2 / r^2 + F r_x^2 r_y^2 / r^3 - F r_y^2 / r].
// fcc with cube axes along x, y, z; the 6 bonds per grain (r / sqrt(2)) (1, +-1, 0), (1, 0, +-1),
// (0, 1, +-1): only the two (1, +-1, 0) have r_x r_y != 0 (r_x^2 = r_y^2 = r^2 / 2); four have
// r_y^2 = r^2 / 2. Per grain: k r^2 / 2 + F r / 2 - 2 F r, so
//   S / gamma = n (k r^2 / 2 - 3 F r / 2).
// Triangular lattice with rows along x; bonds r (1, 0), r (1/2, +-sqrt(3)/2): the two oblique
// bonds have r_x^2 = r^2 / 4, r_y^2 = 3 r^2 / 4. Per grain: 3 k r^2 / 8 + 3 F r / 8 - 3 F r / 2:
//   S / gamma = n (3 k r^2 / 8 - 9 F r / 8).
// Both lattices are centrosymmetric, so S is odd in gamma and the linear formula is exact up to
// O(gamma^2) relative: 1e-12 at gamma = 1e-6. Round-off in the bond vectors (positions of
// size ~L, displacements gamma r_y ~ 1e-6) limits the relative accuracy of S / gamma to ~1e-9;
// the tolerance is 1e-6. P is compared with 1e-12 relative.
//
// Accumulated strain: shearing fcc by gamma = 2 maps the lattice onto itself (the site
// (i, j, k) a / 2 with i + j + k even goes to (i + 2 j, j, k) a / 2), and shearing the
// triangular lattice (sites (r (i + j / 2), j r sqrt(3) / 2)) by 2 / sqrt(3) shifts row j by
// j r, i.e. by whole bonds. So the stress at 2 + gamma (fcc) and 2 / sqrt(3) + gamma
// (triangular) equals the stress at gamma: this checks the Lees-Edwards image offset
// gamma L_y mod L_x at large strain (for the 10-row triangular box the offset is 10 r, which is
// 2 r modulo L_x = 8 r: the images are shifted by a nontrivial amount).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

#include "protocol/simulation.hpp"
#include "support.hpp"

namespace granrheo {
namespace {

constexpr double kDistance = 0.95;          // nearest-neighbor distance r
constexpr double kForce = 1.0 - kDistance;  // F = k (sigma - r), k = 1

struct Crystal3 {
  std::vector<Vec<3>> sites;
  Box<3> box;
};

// fcc, `cells` cubic cells of side a = r sqrt(2) per edge.
Crystal3 fcc(int cells) {
  const double a = kDistance * std::sqrt(2.0);
  const std::vector<Vec<3>> basis = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  Crystal3 crystal;
  crystal.box = Box<3>::cube(cells * a);
  for (int i = 0; i < cells; ++i) {
    for (int j = 0; j < cells; ++j) {
      for (int k = 0; k < cells; ++k) {
        for (const auto& b : basis)
          crystal.sites.push_back({a * (i + b[0]), a * (j + b[1]), a * (k + b[2])});
      }
    }
  }
  return crystal;
}

struct Crystal2 {
  std::vector<Vec<2>> sites;
  Box<2> box;
};

// Triangular lattice: `rows` (even) rows along x of `per_row` grains, row height r sqrt(3)/2.
Crystal2 triangular(int per_row, int rows) {
  const double height = kDistance * std::sqrt(3.0) / 2.0;
  Crystal2 crystal;
  crystal.box.length = {per_row * kDistance, rows * height};
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < per_row; ++i) {
      crystal.sites.push_back({kDistance * (i + 0.5 * (j % 2)), height * j});
    }
  }
  return crystal;
}

struct Measured {
  StressSample stress;
  double max_acceleration = 0.0;
};

template <int D>
Measured measure(std::vector<Vec<D>> sites, const Box<D>& box, double gamma) {
  for (auto& site : sites) site[0] += gamma * site[1];
  auto particles = testing::grains_at<D>(sites, std::vector<double>(sites.size(), 0.5));
  LeesEdwards<D> boundary(
      box, [gamma](double) { return gamma; }, [](double) { return 0.0; });
  protocol::Simulation<D> simulation(std::move(particles), std::move(boundary),
                                     contact::spring_dashpot(1.0, 1.0), 1e-3, 0.3, 0);
  Measured measured;
  measured.stress = simulation.step_observed(0);
  for (std::size_t i = 0; i < simulation.particles.size(); ++i) {
    for (int d = 0; d < D; ++d) {
      measured.max_acceleration =
          std::max(measured.max_acceleration, std::abs(simulation.particles.acceleration[d][i]));
    }
  }
  return measured;
}

void expect_static_parts(const Measured& m, double coordination, double modulus_scale) {
  EXPECT_EQ(m.stress.shear_stress_dissipative, 0.0);
  // The kinetic part comes from the full-step velocity (dt/2) a of the residual forces, |a| below
  // 1e-12 of the force scale (checked below): m v_x v_y ~ 1e-30 per grain. Where the elastic part
  // cancels to an exact zero (the unstrained lattice), only that remains.
  EXPECT_NEAR(m.stress.shear_stress, m.stress.shear_stress_elastic,
              1e-15 * std::abs(m.stress.shear_stress_elastic) + 1e-28 * modulus_scale);
  EXPECT_DOUBLE_EQ(m.stress.contact_number, coordination);
  // A Bravais lattice under affine strain is in equilibrium: every bond r has a partner -r.
  EXPECT_LT(m.max_acceleration, 1e-12 * modulus_scale);
}

const double kFccDensity = std::sqrt(2.0) / std::pow(kDistance, 3);
const double kFccPressure = 2.0 * kFccDensity * kDistance * kForce;
const double kFccModulus = kFccDensity * (0.5 * kDistance * kDistance - 1.5 * kForce * kDistance);

TEST(Crystal, FccPressureAndZeroShearStress) {
  const Crystal3 c = fcc(4);
  const Measured m = measure<3>(c.sites, c.box, 0.0);
  std::cout << "[crystal] fcc P=" << m.stress.pressure << " expected " << kFccPressure
            << " relative error " << m.stress.pressure / kFccPressure - 1.0 << "\n";
  EXPECT_NEAR(m.stress.pressure, kFccPressure, 1e-12 * kFccPressure);
  EXPECT_NEAR(m.stress.shear_stress, 0.0, 1e-14 * kFccPressure);
  EXPECT_NEAR(m.stress.elastic_energy, c.sites.size() * 6 * 0.5 * kForce * kForce,
              1e-12 * c.sites.size() * kForce * kForce);
  expect_static_parts(m, 12.0, kForce);
}

void expect_fcc_modulus(double base_strain) {
  const double gamma = 1e-6;
  const Crystal3 c = fcc(4);
  const Measured m = measure<3>(c.sites, c.box, base_strain + gamma);
  std::cout << "[crystal] fcc strain " << base_strain << "+" << gamma
            << " S/gamma=" << m.stress.shear_stress / gamma << " expected " << kFccModulus
            << " relative error " << m.stress.shear_stress / gamma / kFccModulus - 1.0 << "\n";
  EXPECT_NEAR(m.stress.shear_stress / gamma, kFccModulus, 1e-6 * kFccModulus);
  EXPECT_NEAR(m.stress.pressure, kFccPressure, 1e-9 * kFccPressure);
  expect_static_parts(m, 12.0, kForce);
}

TEST(Crystal, FccAffineShearModulus) { expect_fcc_modulus(0.0); }

TEST(Crystal, FccAffineShearModulusAfterStrainTwo) { expect_fcc_modulus(2.0); }

const double kTriangularDensity = 2.0 / (std::sqrt(3.0) * kDistance * kDistance);
const double kTriangularPressure = 1.5 * kTriangularDensity * kDistance * kForce;
const double kTriangularModulus =
    kTriangularDensity * (3.0 / 8.0 * kDistance * kDistance - 9.0 / 8.0 * kForce * kDistance);

TEST(Crystal, TriangularPressureAndZeroShearStress) {
  const Crystal2 c = triangular(8, 10);
  const Measured m = measure<2>(c.sites, c.box, 0.0);
  std::cout << "[crystal] triangular P=" << m.stress.pressure << " expected " << kTriangularPressure
            << " relative error " << m.stress.pressure / kTriangularPressure - 1.0 << "\n";
  EXPECT_NEAR(m.stress.pressure, kTriangularPressure, 1e-12 * kTriangularPressure);
  EXPECT_NEAR(m.stress.shear_stress, 0.0, 1e-14 * kTriangularPressure);
  EXPECT_NEAR(m.stress.elastic_energy, c.sites.size() * 3 * 0.5 * kForce * kForce,
              1e-12 * c.sites.size() * kForce * kForce);
  expect_static_parts(m, 6.0, kForce);
}

void expect_triangular_modulus(double base_strain) {
  const double gamma = 1e-6;
  const Crystal2 c = triangular(8, 10);
  const Measured m = measure<2>(c.sites, c.box, base_strain + gamma);
  std::cout << "[crystal] triangular strain " << base_strain << "+" << gamma
            << " S/gamma=" << m.stress.shear_stress / gamma << " expected " << kTriangularModulus
            << " relative error " << m.stress.shear_stress / gamma / kTriangularModulus - 1.0
            << "\n";
  EXPECT_NEAR(m.stress.shear_stress / gamma, kTriangularModulus, 1e-6 * kTriangularModulus);
  EXPECT_NEAR(m.stress.pressure, kTriangularPressure, 1e-9 * kTriangularPressure);
  expect_static_parts(m, 6.0, kForce);
}

TEST(Crystal, TriangularAffineShearModulus) { expect_triangular_modulus(0.0); }

TEST(Crystal, TriangularAffineShearModulusAfterOneBondShiftPerRow) {
  expect_triangular_modulus(2.0 / std::sqrt(3.0));
}

}  // namespace
}  // namespace granrheo
