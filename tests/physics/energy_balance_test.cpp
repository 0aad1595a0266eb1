// Energy balance of a sheared jammed packing: the boundary's work equals the dashpot
// dissipation plus the change of the stored energy, W = D + dE, to the scheme's second order.
//
// Derivation (continuous SLLOD, paper eqs. 1-4 and 7). Stored energy E = U + K with U the
// elastic energy of the contacts and K = sum_i |p_i|^2 / 2m the *peculiar* kinetic energy (what
// step_observed reports as kinetic_energy). With dr_i/dt = p_i/m + gamma_dot y_i e_x and
// dp_i/dt = F_i - gamma_dot p_i,y e_x, F_i = F_i^el + F_i^dis, and grad_i U = -F_i^el:
//   dE/dt = sum_i p_i . F_i^dis / m  -  gamma_dot sum_i p_i,x p_i,y / m
//           - gamma_dot sum_i y_i F_i,x^el.
// The last sum is over pairs: sum_{i<j} r_ij,y f_ij,x^el (r_ij,y with the Lees-Edwards period).
// For the dashpot f_ij^dis = -eta v_ij n_ij with the full normal velocity
// v_ij = n_ij . (p_i - p_j)/m + gamma_dot r_ij,y n_ij,x (paper eq. 2), so
//   sum_i p_i . F_i^dis / m = sum_{i<j} (-eta v_ij)(v_ij - gamma_dot r_ij,y n_ij,x)
//                           = -sum_{i<j} eta v_ij^2 - gamma_dot sum_{i<j} r_ij,y f_ij,x^dis.
// Central forces have r_y f_x = r_x f_y, and with S = -(1/V)[sum_{i<j} r_ij,x f_ij,y +
// sum_i p_i,x p_i,y / m] (observe/stress.hpp, paper eq. 7 with the 1/m kinetic term):
//   dE/dt = V S gamma_dot - sum_contacts eta v_ij^2,
// i.e. W = V int S dgamma = D + dE, D = int sum_contacts eta v_ij^2 dt: with this sign of S the
// boundary does positive work on the grains. The kinetic term of S is needed: it is the work of
// the SLLOD term -gamma_dot p_y e_x on the peculiar momenta.
//
// Discretisation (integrate/sllod_leapfrog.hpp). step_observed(n) reports S_n, U(r_n) and K at
// the full-step velocity v_n = v_{n-1/2} + (dt/2) a_n. The engine does not expose the dashpot
// force of a contact, so the test recomputes each contact's normal velocity at step n from
// what the step leaves behind: the contacts of r_n with their n_ij
// (SllodLeapfrog::contacts), v_n = v_{n+1/2} - (dt/2) a_n (the arrays after the step hold
// v_{n+1/2} and a_n) and y_n = y_{n+1} - dt v_{n+1/2,y} (the drift moves y by dt v_y only), so
// v_ij = (v_n,i - v_n,j) . n_ij + gamma_dot_n r_ij,y n_ij,x, r_ij,y the nearest y image of
// y_n,i - y_n,j (a contact is shorter than L_y / 2). This is the velocity the reported K uses;
// the dashpot itself was fed the corrected prediction v*_n, which differs from v_n by the
// fixed-point residual (dt/2)(a_n^(0) - a_n^(1)): the predictor's error (dt/2)(a_{n-1} - a_n),
// O(dt^2), times c dt / 2 after the one correction (docs/physics.md), so both give the same
// dissipation to second order. The power V S_n gamma_dot_n and the dissipation rate D_n are
// integrated with the trapezoid rule on the step values, the rule that matches the leapfrog:
// with v_n the mean of the half-step velocities, v_{n+1/2} = v_{n-1/2} + dt a_n gives exactly
//   K_{n+1} - K_n = (dt/2) m (a_n . v_n + a_{n+1} . v_{n+1}) + (dt^2/8) m (|a_n|^2 - |a_{n+1}|^2),
// a trapezoid plus a telescoping term, whatever the accelerations (also across the jump of the
// dashpot force where a contact opens or closes). What is left of R = W - D - dE is the
// trapezoid's error on U along each step's drift (O(dt^3) per step; O(k |dr|^2) = O(dt^2) where a
// contact opens or closes, at a fixed number of such events) and the v*_n above (also in the
// SLLOD term, which the engine evaluates with v*_n,y): O(dt^2) over a fixed duration.
//
// Kinks. Where gamma_dot jumps at a step time t_n (the end of the step strain's ramp), the
// kick of step n stands for [t_n - dt/2, t_n + dt/2], half before and half after the jump, so
// gamma_dot(t_n) is given the mean of its one-sided values; either one-sided value would be an
// O(dt) error of that one kick (and of R). The steady shear starts at t = 0 with gamma_dot
// already on, which needs no such care: t = 0 is the start of the trapezoid and of the
// trajectory.
//
// Order of the residual. The scheme is second order, but at the paper's dt = 0.2 the stiffest
// dashpot modes of a jammed packing have c dt up to ~1.4 (docs/physics.md, the stability
// check), far from the asymptotic regime: measured, R = a dt^2 + (higher orders) with the two
// of opposite sign, the higher orders dominating at dt >= 0.1 (|R| falls by ~20 from 0.2 to 0.1)
// and R changing sign between 0.1 and 0.05 (so the ratio from 0.05 to 0.025 is only 1.2-1.9). The
// dt^2 law shows below dt = 0.05. So the test runs dt = 0.2, 0.1, ..., 0.00625 and checks,
// for each strain history and both dimensions:
//  - the envelope |R| / W < dt^2 at every dt (the largest measured |R| / (W dt^2) is 0.54, 3D
//    step strain at dt = 0.2, over this packing and, N = 128 and 256, seeds 5, 7 and 9; at
//    dt <= 0.05 it is at most 0.16);
//  - at the smallest dt, 0.00625: |R| < 1.5e-5 W (measured at most 5.9e-6 over the same
//    packings: 2.5 times that);
//  - the asymptotic order: |R| falls by a factor within [2.5, 5] from dt = 0.025 to 0.0125 and
//    from 0.0125 to 0.00625 (4 for a pure dt^2 error; the higher orders, of opposite sign, lower
//    them: measured 2.96-3.45 and 3.43-4.18 here, 2.61-3.69 and 2.96-4.14 over the packings
//    above; a first-order error, e.g. gamma_dot(t_n) one-sided at the ramp's end, gives 2.0,
//    measured).
// The packings are small (N = 256 in 3D at phi = 0.70 and 2D at phi = 0.87, both above
// jamming) and keep the run short; under the sanitizers (GRANRHEO_SANITIZED) N = 128.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "core/strain_protocol.hpp"
#include "protocol/preparation.hpp"
#include "protocol/simulation.hpp"
#include "support.hpp"

namespace granrheo {
namespace {

#ifdef GRANRHEO_SANITIZED
constexpr std::int64_t kBalanceGrains = 128;
#else
constexpr std::int64_t kBalanceGrains = 256;
#endif

constexpr double kEta = 1.0;

// The protocols of `granrheo run` (core/strain_protocol.hpp), each over `duration`.
struct StrainHistory {
  std::string name;
  StrainProtocol protocol;
  double duration;
};

// gamma0 (1 - cos omega t) (paper eq. 6), gamma0 = 0.1, omega = 0.05: one cycle, rounded to a
// multiple of the largest dt.
StrainHistory oscillatory() {
  const StrainProtocol protocol = StrainProtocol::oscillatory(0.1, 0.05, 1.0);
  return {"oscillatory", protocol, 0.2 * std::round(protocol.period() / 0.2)};
}

// gamma_dot t, gamma_dot = 1e-3, to strain 0.2.
StrainHistory steady() { return {"steady", StrainProtocol::steady(1e-3, 0.2, 0.0), 200.0}; }

// Linear ramp to 0.05 over t = 20, then held for t = 200. The ramp ends at a step time for every
// dt used; there the protocol's gamma_dot is the mean of its one-sided values (header).
StrainHistory step_strain() {
  return {"step", StrainProtocol::relaxation(0.05, 20.0, 200.0), 220.0};
}

// An amplitude sweep of two points of one cycle each at omega = 0.1 (gamma0 0.05, then 0.1):
// the points join at rest, with no kink; rounded to a multiple of the largest dt.
StrainHistory sweep() {
  const StrainProtocol protocol =
      StrainProtocol::sweep("amplitude-sweep", {0.05, 0.1}, {0.1, 0.1}, 1.0, 0.0);
  return {"sweep", protocol, 0.2 * std::round(protocol.duration() / 0.2)};
}

struct Balance {
  double work = 0.0;         // W = V int S gamma_dot dt
  double dissipation = 0.0;  // D = int sum eta v_ij^2 dt
  double stored = 0.0;       // dE = E(t_end) - E(0)
  // D from the engine's own dissipation rate (StressSample::dissipation_rate, the D column of
  // timeseries.csv): the dashpots' -f_dis v_ij at the velocity they were fed, v*_n, which
  // differs from v_n at O(dt^2) (header), so it must close the balance as well.
  double engine_dissipation = 0.0;
  double residual() const { return work - dissipation - stored; }
  double engine_residual() const { return work - engine_dissipation - stored; }
};

template <int D>
const protocol::Packing<D>& packing() {
  static const protocol::Packing<D> prepared =
      protocol::prepare_packing<D>(testing::paper_mix(kBalanceGrains, D == 3 ? 0.70 : 0.87, 5));
  return prepared;
}

// sum over the contacts of step n of eta v_ij^2, from the state step_observed(n) left (header).
template <int D>
double dissipation_rate(const protocol::Simulation<D>& simulation) {
  const Particles<D>& grains = simulation.particles;
  const double half_dt = 0.5 * simulation.dt();
  const double dt = simulation.dt();
  const double length_y = simulation.boundary.box().length[1];
  const double rate = simulation.boundary.strain_rate();  // still that of t_n
  double sum = 0.0;
  simulation.contacts().for_each_contact(
      grains.size(),
      [&](std::uint32_t i, std::uint32_t j, const std::array<double, D>& unit, double) {
        double normal_velocity = 0.0;
        for (int d = 0; d < D; ++d) {
          const double vi = grains.velocity[d][i] - half_dt * grains.acceleration[d][i];
          const double vj = grains.velocity[d][j] - half_dt * grains.acceleration[d][j];
          normal_velocity += (vi - vj) * unit[d];
        }
        const double yi = grains.position[1][i] - dt * grains.velocity[1][i];
        const double yj = grains.position[1][j] - dt * grains.velocity[1][j];
        double ry = yi - yj;
        ry -= length_y * std::round(ry / length_y);
        normal_velocity += rate * ry * unit[0];
        sum += kEta * normal_velocity * normal_velocity;
      });
  return sum;
}

template <int D>
Balance run_balance(const StrainHistory& history, double dt) {
  const protocol::Packing<D>& prepared = packing<D>();
  const StrainProtocol strain = history.protocol;
  LeesEdwards<D> boundary(
      prepared.box, [strain](double t) { return strain.strain(t); },
      [strain](double t) { return strain.strain_rate(t); });
  protocol::Simulation<D> simulation(prepared.particles, std::move(boundary),
                                     contact::spring_dashpot(1.0, kEta), dt, 0.3);
  const double volume = simulation.boundary.box().volume();
  const Step steps = static_cast<Step>(std::llround(history.duration / dt));
  Balance balance;
  double previous_power = 0.0, previous_dissipation = 0.0, previous_engine = 0.0;
  double initial_energy = 0.0;
  for (Step n = 0; n <= steps; ++n) {
    const StressSample sample = simulation.step_observed(n);
    const double power = volume * sample.shear_stress * simulation.boundary.strain_rate();
    const double dissipation = dissipation_rate(simulation);
    const double energy = sample.elastic_energy + sample.kinetic_energy;
    if (n == 0) {
      initial_energy = energy;
    } else {
      balance.work += 0.5 * dt * (previous_power + power);
      balance.dissipation += 0.5 * dt * (previous_dissipation + dissipation);
      balance.engine_dissipation += 0.5 * dt * (previous_engine + sample.dissipation_rate);
    }
    if (n == steps) balance.stored = energy - initial_energy;
    previous_power = power;
    previous_dissipation = dissipation;
    previous_engine = sample.dissipation_rate;
  }
  std::cout << "[energy-balance] " << D << "D " << history.name << " dt=" << dt
            << " W=" << balance.work << " D=" << balance.dissipation << " dE=" << balance.stored
            << " R=" << balance.residual() << " R/W=" << balance.residual() / balance.work
            << " engine R/W=" << balance.engine_residual() / balance.work << "\n";
  return balance;
}

template <int D>
void expect_second_order_balance(const StrainHistory& history) {
  ASSERT_TRUE(packing<D>().relaxation.converged);
  const std::vector<double> dts = {0.2, 0.1, 0.05, 0.025, 0.0125, 0.00625};
  std::vector<double> residuals, engine_residuals;
  for (double dt : dts) {
    const Balance balance = run_balance<D>(history, dt);
    ASSERT_GT(balance.work, 0.0);
    const double relative = std::abs(balance.residual()) / balance.work;
    const double engine_relative = std::abs(balance.engine_residual()) / balance.work;
    // The dt^2 envelope (header): above the largest measured |R| / (W dt^2), 0.54.
    EXPECT_LT(relative, dt * dt) << "dt = " << dt;
    EXPECT_LT(engine_relative, dt * dt) << "dt = " << dt;
    residuals.push_back(relative);
    engine_residuals.push_back(engine_relative);
  }
  for (std::size_t k = 0; k + 1 < dts.size(); ++k) {
    const double ratio = residuals[k] / residuals[k + 1];
    std::cout << "[energy-balance] " << D << "D " << history.name << " |R| ratio dt=" << dts[k]
              << "/" << dts[k + 1] << ": " << ratio << "\n";
    // The asymptotic order, from the three smallest dt (header): dt^2 gives 4, dt gives 2.
    if (dts[k] <= 0.025) {
      EXPECT_GT(ratio, 2.5) << "dt = " << dts[k];
      EXPECT_LT(ratio, 5.0) << "dt = " << dts[k];
    }
  }
  // The absolute bound at the smallest dt (header): 2.5 times the largest measured, 5.9e-6.
  EXPECT_LT(residuals.back(), 1.5e-5);
  EXPECT_LT(engine_residuals.back(), 1.5e-5);
}

TEST(EnergyBalance, Oscillatory3D) { expect_second_order_balance<3>(oscillatory()); }
TEST(EnergyBalance, Steady3D) { expect_second_order_balance<3>(steady()); }
TEST(EnergyBalance, StepStrain3D) { expect_second_order_balance<3>(step_strain()); }
TEST(EnergyBalance, Sweep3D) { expect_second_order_balance<3>(sweep()); }
TEST(EnergyBalance, Oscillatory2D) { expect_second_order_balance<2>(oscillatory()); }
TEST(EnergyBalance, Steady2D) { expect_second_order_balance<2>(steady()); }
TEST(EnergyBalance, StepStrain2D) { expect_second_order_balance<2>(step_strain()); }
TEST(EnergyBalance, Sweep2D) { expect_second_order_balance<2>(sweep()); }

}  // namespace
}  // namespace granrheo
