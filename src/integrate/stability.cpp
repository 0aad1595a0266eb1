#include "integrate/stability.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace granrheo {

std::array<double, 9> step_map(double spring, double damping, int corrections, double relaxation) {
  // The steps of SllodLeapfrog::step for a = -omega^2 x - c v, on X = x, U = dt v_{n-1/2},
  // B = dt^2 a_{n-1}; A = dt^2 a_n:
  //   1. predictor    dt v*_n = U + B / 2,            A = -spring X - damping (U + B / 2)
  //   2. corrections  dt v*_n = theta (U + A / 2) + (1 - theta) dt v*_n,
  //                   A = -spring X - damping dt v*_n   (theta = relaxation, 1 for the plain
  //                   fixed point)
  //   3. kick         U' = U + A
  //   4. drift        X' = X + U',  B' = A
  std::array<double, 9> map{};
  for (int column = 0; column < 3; ++column) {
    const double x = column == 0 ? 1.0 : 0.0;
    const double u = column == 1 ? 1.0 : 0.0;
    const double b = column == 2 ? 1.0 : 0.0;
    double predicted = u + 0.5 * b;
    double a = -spring * x - damping * predicted;
    for (int pass = 0; pass < corrections; ++pass) {
      predicted = relaxation * (u + 0.5 * a) + (1.0 - relaxation) * predicted;
      a = -spring * x - damping * predicted;
    }
    const double u_next = u + a;
    map[0 * 3 + column] = x + u_next;
    map[1 * 3 + column] = u_next;
    map[2 * 3 + column] = a;
  }
  return map;
}

double step_map_spectral_radius(double spring, double damping, int corrections, double relaxation) {
  const std::array<double, 9> map = step_map(spring, damping, corrections, relaxation);
  Eigen::Matrix3d matrix;
  for (int row = 0; row < 3; ++row) {
    for (int column = 0; column < 3; ++column) matrix(row, column) = map[row * 3 + column];
  }
  return Eigen::EigenSolver<Eigen::Matrix3d>(matrix, false).eigenvalues().cwiseAbs().maxCoeff();
}

namespace {

// A mode counts as amplified above this spectral radius: the undamped and the free modes sit
// at exactly 1, and the eigenvalue solver's round-off is ~1e-15.
constexpr double kAmplified = 1.0 + 1e-9;

// The smallest s in (0, s_max] with unstable(s), by a geometric grid from s_min and bisection;
// infinity if none is found.
template <class Unstable>
double first_unstable(double s_min, double s_max, Unstable&& unstable) {
  if (!(s_min > 0.0) || !std::isfinite(s_max)) return std::numeric_limits<double>::infinity();
  double stable = 0.0;
  for (double s = s_min; s <= s_max; s *= 1.01) {
    if (!unstable(s)) {
      stable = s;
      continue;
    }
    double low = stable, high = s;
    for (int bisection = 0; bisection < 60; ++bisection) {
      const double middle = 0.5 * (low + high);
      (unstable(middle) ? high : low) = middle;
    }
    return high;
  }
  return std::numeric_limits<double>::infinity();
}

// The scale of the search for a mode's parameter s: c dt (or, without a dashpot, omega dt) per
// unit of s, so that the grid spans c dt from 1e-6 to 1e6.
double search_scale(double spring, double damping) {
  return damping > 0.0 ? damping : std::sqrt(spring);
}

}  // namespace

double stable_eigenvalue_limit(double dt, double k, double eta, double mass, int corrections) {
  // Per unit eigenvalue: (omega dt)^2 = k dt^2 / m, c dt = eta dt / m.
  const double spring = k * dt * dt / mass;
  const double damping = eta * dt / mass;
  const double scale = search_scale(spring, damping);
  return first_unstable(1e-6 / scale, 1e6 / scale, [&](double lambda) {
    return step_map_spectral_radius(spring * lambda, damping * lambda, corrections) > kAmplified;
  });
}

double largest_stable_dt(double lambda, double k, double eta, double mass, int corrections) {
  const double spring = k * lambda / mass;  // (omega dt)^2 = spring dt^2
  const double damping = eta * lambda / mass;
  const double scale = search_scale(spring, damping);
  return first_unstable(1e-6 / scale, 1e6 / scale, [&](double dt) {
    return step_map_spectral_radius(spring * dt * dt, damping * dt, corrections) > kAmplified;
  });
}

}  // namespace granrheo
