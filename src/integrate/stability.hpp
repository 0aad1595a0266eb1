// Linear stability of the integrator (integrate/sllod_leapfrog.hpp) on a packing's contacts.
//
// Linearised about a configuration, the normal spring-dashpot contacts (paper eqs. 1-2) give
//   m d^2x/dt^2 = -k L x - eta L dx/dt,
//   L = sum over contacts w_c (e_i - e_j)(e_i - e_j)^T (x) n_ij n_ij^T,
// with the contact law's stiffness k w_c and damping eta w_c of each contact (ModeScale,
// contact/contact_record.hpp: k, eta and w_c = 1 for the paper's linear law; (3/2) k, eta and
// sqrt(R* delta) for the Hertzian one). The geometric part of the stiffness,
// -(f_ij / |r_ij|)(1 - n_ij n_ij^T), is left out: it is of the order of the overlap (~1e-2 k in
// the paper's packings) and only softens (with it, stiffness and damping would no longer share
// their eigenvectors, a change of that order). L is symmetric and positive semi-definite, so
// each eigenvector of L is a mode with eigenvalue lambda >= 0 obeying
//   x'' = -omega^2 x - c x',   omega^2 = k lambda / m,   c = eta lambda / m.
// One step of the scheme maps (x_n, v_{n-1/2}, a_{n-1}) of a mode linearly to the next
// (step_map); the mode stays bounded when the map's spectral radius is at most 1. For the dashpot
// alone this gives c dt < 1 with the predictor alone and c dt < 2 with one correction; for the
// spring alone the leapfrog bound omega dt < 2 (tests/unit/integrate/stability_test.cpp derives
// them). A packing is stable when every eigenvalue of L lies below the smallest unstable lambda
// (stable_eigenvalue_limit). The SLLOD term couples a mode to the shear only at the strain rate,
// which is small against c here (1e-2 against ~1), and is left out.
//
// The largest eigenvalue of L is bracketed (contact_spectrum): from below by the Rayleigh
// quotient of a power iteration (any vector's quotient is a lower bound), from above by
// max over contacts (d_i + d_j), d_i the sum of the weights w_c of grain i's contacts (its
// contact number for the linear law): L <= L_graph (x) 1 because n n^T <= 1, and the largest
// eigenvalue of a graph Laplacian with positive edge weights is at most the largest d_i + d_j
// over its edges (Anderson & Morley, Linear Multilinear Algebra 18, 141 (1985), for unit
// weights; parallel edges counted in the degrees). With weights: L_graph = B W B^T (B the
// signed incidence matrix, W the weights) has the nonzero eigenvalues of B^T B W, whose
// entries are bounded by those of |B|^T |B| W; that matrix's column f sums to 2 w_f plus the
// weights of the edges that share a grain with f, i.e. d_i + d_j for f = (i, j), and its
// spectral radius, which bounds B^T B W's, is at most its largest column sum.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "integrate/contact_forces.hpp"

namespace granrheo {

// The frictional check's threshold: a mode counts as amplified when the linearised step's norm
// grows faster than this per step (integrate/frictional_stability.hpp says why).
inline constexpr double kFrictionalAmplified = 1.0 + 1e-3;
// The steps of a frictional check before the first step and of a recheck during the run
// (integrate/frictional_stability.hpp says what they resolve).
inline constexpr int kFrictionalCheckSteps = 1000;
inline constexpr int kFrictionalRecheckSteps = 300;

// One step of the scheme with `corrections` velocity corrections for the mode
// x'' = -omega^2 x - c x', in units of the step: spring = (omega dt)^2, damping = c dt. Acts on
// (x_n, dt v_{n-1/2}, dt^2 a_{n-1}); row-major 3x3. `relaxation`: the weight theta of a
// frictional law's relaxed corrections (SllodLeapfrog::relax_prediction); 1 is the plain fixed
// point of the frictionless laws.
std::array<double, 9> step_map(double spring, double damping, int corrections,
                               double relaxation = 1.0);

// Largest modulus of step_map's eigenvalues: the factor by which the mode grows per step.
double step_map_spectral_radius(double spring, double damping, int corrections,
                                double relaxation = 1.0);

// The smallest eigenvalue lambda of L (above) whose mode the scheme amplifies, for time step
// dt, spring constant k, dashpot eta and grain mass m: modes with a smaller eigenvalue stay
// bounded. Found on a geometric grid of ratio 1.01 from lambda with c dt = 1e-6, then by
// bisection (an unstable window narrower than the grid's step below the first could be missed).
double stable_eigenvalue_limit(double dt, double k, double eta, double mass, int corrections);

// The largest dt for which a mode of eigenvalue `lambda` stays bounded (bisection as above).
double largest_stable_dt(double lambda, double k, double eta, double mass, int corrections);

// Bounds on the largest eigenvalue of L for a set of contacts.
struct ContactSpectrum {
  double lower = 0.0;  // Rayleigh quotient of the power iteration's last vector
  double upper = 0.0;  // max over contacts (d_i + d_j), weighted degrees (Z_i + Z_j if w = 1)
  int iterations = 0;
  std::uint64_t contacts = 0;
};

// Power iteration on L over the contacts of `contacts` (found by its last first evaluation),
// from a fixed pseudo-random start (the same bits every time), until the quotient changes by
// less than `tolerance` relative over one iteration or after `max_iterations`. `weight(i, j,
// overlap)` is the contact's w_c (above). Serial; the scratch is two vectors and one weighted
// degree per grain.
template <int D, class Weight>
ContactSpectrum contact_spectrum(std::size_t grains, const ContactSet<D>& contacts, Weight&& weight,
                                 int max_iterations = 300, double tolerance = 1e-6,
                                 std::vector<double>* warm_start = nullptr) {
  ContactSpectrum spectrum;
  std::vector<double> degree(grains, 0.0);
  contacts.for_each_contact(
      grains, [&](std::uint32_t i, std::uint32_t j, const std::array<double, D>&, double overlap) {
        const double w = weight(i, j, overlap);
        degree[i] += w;
        degree[j] += w;
        ++spectrum.contacts;
      });
  contacts.for_each_contact(
      grains, [&](std::uint32_t i, std::uint32_t j, const std::array<double, D>&, double) {
        spectrum.upper = std::max(spectrum.upper, degree[i] + degree[j]);
      });
  if (spectrum.contacts == 0) return spectrum;
  degree = {};
  // x_{k+1} = x_k * 6364136223846793005 + 1442695040888963407 (Knuth's MMIX LCG): a start with
  // a component along every mode, reproducible on any platform.
  std::vector<double> iterate(grains * D), image(grains * D);
  if (warm_start != nullptr && warm_start->size() == iterate.size()) {
    // A recheck during the run starts from the last check's vector: the stiffest mode of a
    // slowly rearranging network changes little, so the iteration converges in fewer sweeps.
    iterate = *warm_start;
  } else {
    std::uint64_t state = 1;
    for (double& value : iterate) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      value = static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5;
    }
  }
  double previous = 0.0;
  for (int iteration = 1; iteration <= max_iterations; ++iteration) {
    std::fill(image.begin(), image.end(), 0.0);
    // image = L iterate: each contact adds w ((v_i - v_j) . n) n to i and subtracts it from j.
    contacts.for_each_contact(grains, [&](std::uint32_t i, std::uint32_t j,
                                          const std::array<double, D>& normal, double overlap) {
      double projection = 0.0;
      for (int d = 0; d < D; ++d) {
        projection += (iterate[i * D + d] - iterate[j * D + d]) * normal[d];
      }
      projection *= weight(i, j, overlap);
      for (int d = 0; d < D; ++d) {
        image[i * D + d] += projection * normal[d];
        image[j * D + d] -= projection * normal[d];
      }
    });
    double numerator = 0.0, norm_squared = 0.0, image_squared = 0.0;
    for (std::size_t a = 0; a < iterate.size(); ++a) {
      numerator += iterate[a] * image[a];
      norm_squared += iterate[a] * iterate[a];
      image_squared += image[a] * image[a];
    }
    if (image_squared == 0.0) break;
    const double quotient = numerator / norm_squared;
    spectrum.lower = std::max(spectrum.lower, quotient);
    spectrum.iterations = iteration;
    if (std::abs(quotient - previous) <= tolerance * quotient) break;
    previous = quotient;
    const double scale = 1.0 / std::sqrt(image_squared);
    for (std::size_t a = 0; a < iterate.size(); ++a) iterate[a] = image[a] * scale;
  }
  if (warm_start != nullptr) *warm_start = std::move(iterate);
  return spectrum;
}

// The same with every weight 1: the paper's linear law.
template <int D>
ContactSpectrum contact_spectrum(std::size_t grains, const ContactSet<D>& contacts,
                                 int max_iterations = 300, double tolerance = 1e-6,
                                 std::vector<double>* warm_start = nullptr) {
  return contact_spectrum<D>(
      grains, contacts, [](std::uint32_t, std::uint32_t, double) { return 1.0; }, max_iterations,
      tolerance, warm_start);
}

// What a run learns about its stability before it starts. c dt = eta lambda dt / m of a mode.
struct StabilityCheck {
  ContactSpectrum spectrum;
  double eigenvalue_limit = 0.0;   // stable_eigenvalue_limit of the run's scheme
  double damping_dt_lower = 0.0;   // c dt with lambda = spectrum.lower
  double damping_dt_upper = 0.0;   // c dt with lambda = spectrum.upper
  double damping_dt_limit = 0.0;   // c dt with lambda = eigenvalue_limit
  double largest_stable_dt = 0.0;  // largest_stable_dt for lambda = spectrum.lower: an upper
                                   // bound on the stable dt (lambda may be larger)
  double damping_dt_limit_one_correction = 0.0;  // the default scheme's limit at this dt
  bool upper_bound_valid = true;  // false: the list was due for a rebuild, contacts may be
                                  // missing (the lower bound still holds)
  bool checked = false;           // false: no check was made (a run with no step left)
  // Frictional laws (integrate/frictional_stability.hpp): the linearised step's growth per step
  // with the run's corrections (0 for a frictionless law), and the fewest corrections up to 8
  // whose step amplifies no mode: kNotSearched when the run's is stable or on a recheck during
  // the run, kNoneStable when no number up to 8 is.
  bool frictional = false;
  double frictional_growth = 0.0;
  static constexpr int kNotSearched = 0;
  static constexpr int kNoneStable = -1;
  int frictional_stable_corrections = kNotSearched;
  bool frictional_amplified() const {
    return frictional && frictional_growth > kFrictionalAmplified;
  }
  // "stable": even the upper bound is below the limit; "unstable": the lower bound is at or
  // above it (the run amplifies a mode and heats its packing); "estimated stable": between.
  const char* verdict() const {
    if (!checked) return "not checked";
    // A frictional law's relaxed corrections are judged by its linearised step alone, an
    // estimate from an iteration (the scalar modes above assume the plain fixed point).
    if (frictional) return frictional_amplified() ? "unstable" : "estimated stable";
    if (spectrum.contacts > 0 && spectrum.lower >= eigenvalue_limit) return "unstable";
    if (upper_bound_valid && spectrum.upper < eigenvalue_limit) return "stable";
    return "estimated stable";
  }
};

// The stability check that lies closest to (or furthest beyond) its limit: for a frictional law
// the one whose linearised step grows the most (its verdict's measure), else the one whose
// lower bound lies nearest the eigenvalue limit.
inline bool closer_to_limit(const StabilityCheck& a, const StabilityCheck& b) {
  auto margin = [](const StabilityCheck& c) {
    if (!c.checked) return -1.0;
    if (c.frictional) return c.frictional_growth;
    return c.eigenvalue_limit > 0.0 ? c.spectrum.lower / c.eigenvalue_limit : -1.0;
  };
  return margin(a) > margin(b);
}

}  // namespace granrheo
