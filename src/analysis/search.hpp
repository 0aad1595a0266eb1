// A one-dimensional minimisation shared by the fits that search one nonlinear parameter
// (model_fit.cpp: gamma_c; flow_curve.cpp: the Herschel-Bulkley exponent), both in log space.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace granrheo::analysis {

struct ScanGoldenResult {
  double u = 0.0;       // the golden-section search's best point
  double value = 0.0;   // f there
  double scan_u = 0.0;  // the scan's best point
  double scan_value = std::numeric_limits<double>::infinity();  // f there
  double a = 0.0, b = 0.0;                                      // the final bracket
};

// Minimises f(u) on [u0, u1]: a scan of `points` (>= 2) evenly spaced u, then a golden-section
// search in the bracket of the best scan point and its neighbours, down to a width
// `tolerance`. The caller decides between u and scan_u (a search that ended worse than the scan
// met rounding noise or a jump in f).
template <class F>
ScanGoldenResult scan_and_golden_section(F&& f, double u0, double u1, int points,
                                         double tolerance) {
  ScanGoldenResult out;
  const double du = (u1 - u0) / (points - 1);
  int best = 0;
  for (int j = 0; j < points; ++j) {
    const double value = f(u0 + j * du);
    if (value < out.scan_value) {
      out.scan_value = value;
      best = j;
    }
  }
  out.scan_u = u0 + best * du;
  double a = u0 + std::max(best - 1, 0) * du, b = u0 + std::min(best + 1, points - 1) * du;
  const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;  // 1 / golden ratio
  double c = b - ratio * (b - a), d = a + ratio * (b - a);
  double fc = f(c), fd = f(d);
  while (b - a > tolerance) {
    if (fc <= fd) {  // minimum in [a, d]: d becomes the upper end, c the new inner right point
      b = d;
      d = c;
      fd = fc;
      c = b - ratio * (b - a);
      fc = f(c);
    } else {  // minimum in [c, b]
      a = c;
      c = d;
      fc = fd;
      d = a + ratio * (b - a);
      fd = f(d);
    }
  }
  out.u = fc <= fd ? c : d;
  out.value = std::min(fc, fd);
  out.a = a;
  out.b = b;
  return out;
}

}  // namespace granrheo::analysis
