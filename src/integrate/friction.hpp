// The kinematics of a frictional contact, written once for the pair loop
// (integrate/contact_forces.hpp) and its O(N^2) reference (integrate/reference_forces.hpp).
//
// Grain i at r_i with radius R_i touches grain j across n = r_ij / |r_ij| (from j to i; r_ij
// includes the Lees-Edwards image shift). The contact point sits in the middle of the overlap
// delta, at lever arms a_i = R_i - delta/2 from i and a_j = R_j - delta/2 from j, so that
// a_i + a_j = |r_ij| and the torques of a pair conserve angular momentum to round-off:
//   tau_i = -a_i n x F_t,   tau_j = -a_j n x F_t
// (F_t acts on i at r_i - a_i n and -F_t on j at r_j + a_j n). The relative velocity of the
// contact points is
//   v_c = (v_i - v_j) + gamma_dot r_ij,y e_x - (a_i w_i + a_j w_j) x n
// with peculiar velocities v (the streaming term makes them lab-frame velocities, as for the
// normal dashpot) and lab-frame spins w: the affine flow carries no spin of its own in the SLLOD
// equations, and a grain's spin is its angular velocity in the lab (docs/friction.md derives
// it). Its tangential part v_t = v_c - (v_c . n) n drives the dashpot; its normal part is the
// normal law's v_n.
//
// The stretch xi is the tangential displacement of the contact points since the contact
// formed. It is a position-like variable, advanced with the drift from step n-1 to n:
//   d     = (r_ij,n - r_ij,n-1) - dt (a_i w_i + a_j w_j)_{n-1/2} x m,   m = (r_ij,n + r_ij,n-1)/|.|
//   xi_n  = xi_{n-1} + d - (d . m) m
// r_ij,n - r_ij,n-1 is the drift of the pair exactly (peculiar and affine parts, the image shift
// included), m the midpoint normal: the midpoint rule, second order as the drift is. xi_n is then
// turned into the tangent plane of n_n with its length kept (as LAMMPS's pair granular does in
// its linear_history tangential model; gran/*/history only drop the normal part), so that a
// rigid rotation of the pair neither stretches nor shortens the spring. LAMMPS takes the lever
// arms as the full radii; a_i + a_j = |r_ij| here keeps the angular momentum exact (a
// difference of O(delta / R) in the torques).
// In 2D a spin is its z component: w x n = w (-n_y, n_x), and n x F = n_x F_y - n_y F_x.
#pragma once

#include <array>
#include <cmath>

#include "core/particles.hpp"

namespace granrheo::friction {

template <int D>
using Spin = std::array<double, Particles<D>::kSpinComponents>;
template <int D>
using Vector = std::array<double, D>;

// w x n.
template <int D>
Vector<D> spin_cross(const Spin<D>& w, const Vector<D>& n) {
  if constexpr (D == 2) {
    return {-w[0] * n[1], w[0] * n[0]};
  } else {
    return {w[1] * n[2] - w[2] * n[1], w[2] * n[0] - w[0] * n[2], w[0] * n[1] - w[1] * n[0]};
  }
}

// n x f.
template <int D>
Spin<D> normal_cross(const Vector<D>& n, const Vector<D>& f) {
  if constexpr (D == 2) {
    return {n[0] * f[1] - n[1] * f[0]};
  } else {
    return {n[1] * f[2] - n[2] * f[1], n[2] * f[0] - n[0] * f[2], n[0] * f[1] - n[1] * f[0]};
  }
}

// The lever arms a_i, a_j of a contact (header comment).
struct LeverArms {
  double own = 0.0;
  double other = 0.0;
};
inline LeverArms lever_arms(double radius_i, double radius_j, double overlap) {
  return {radius_i - 0.5 * overlap, radius_j - 0.5 * overlap};
}

// a_i w_i + a_j w_j.
template <int D>
Spin<D> contact_spin(const LeverArms& arms, const Spin<D>& spin_i, const Spin<D>& spin_j) {
  Spin<D> w;
  for (std::size_t a = 0; a < w.size(); ++a) w[a] = arms.own * spin_i[a] + arms.other * spin_j[a];
  return w;
}

// The tangential part v_t of the contact points' relative velocity, given the translational part
// v_i - v_j + gamma_dot r_ij,y e_x (whose normal part the pair loop also needs).
template <int D>
Vector<D> tangential_velocity(const Vector<D>& translational, const Spin<D>& contact_spin,
                              const Vector<D>& n) {
  const Vector<D> rolling = spin_cross<D>(contact_spin, n);
  Vector<D> v;
  double normal = 0.0;
  for (int d = 0; d < D; ++d) {
    v[d] = translational[d] - rolling[d];
    normal += v[d] * n[d];
  }
  for (int d = 0; d < D; ++d) v[d] -= normal * n[d];
  return v;
}

// xi_n from xi_{n-1}, the pair's separations at steps n-1 and n, the contact spin at n-1/2 and
// the normal n_n (header comment).
template <int D>
Vector<D> advance_stretch(const Vector<D>& stretch, const Vector<D>& separation_before,
                          const Vector<D>& separation_now, const Spin<D>& contact_spin,
                          const Vector<D>& n, double dt) {
  Vector<D> mid;
  double mid_squared = 0.0;
  for (int d = 0; d < D; ++d) {
    mid[d] = separation_now[d] + separation_before[d];
    mid_squared += mid[d] * mid[d];
  }
  const double inverse = 1.0 / std::sqrt(mid_squared);
  for (int d = 0; d < D; ++d) mid[d] *= inverse;
  const Vector<D> rolling = spin_cross<D>(contact_spin, mid);
  Vector<D> step;
  double along = 0.0;
  for (int d = 0; d < D; ++d) {
    step[d] = separation_now[d] - separation_before[d] - dt * rolling[d];
    along += step[d] * mid[d];
  }
  Vector<D> xi;
  double length_squared = 0.0, normal = 0.0;
  for (int d = 0; d < D; ++d) {
    xi[d] = stretch[d] + step[d] - along * mid[d];
    length_squared += xi[d] * xi[d];
    normal += xi[d] * n[d];
  }
  double projected_squared = 0.0;
  for (int d = 0; d < D; ++d) {
    xi[d] -= normal * n[d];
    projected_squared += xi[d] * xi[d];
  }
  if (projected_squared > 0.0) {
    const double scale = std::sqrt(length_squared / projected_squared);
    for (int d = 0; d < D; ++d) xi[d] *= scale;
  }
  return xi;
}

}  // namespace granrheo::friction
