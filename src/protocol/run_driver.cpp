#include "protocol/run_driver.hpp"

#include <algorithm>
#include <cmath>

#include "contact/laws.hpp"
#include "integrate/frictional_stability.hpp"

namespace granrheo::protocol {

Step total_steps(const ShearRun& run) {
  // The small allowance keeps an exact multiple (e.g. a period of 100 dt) from gaining a step.
  return static_cast<Step>(std::ceil(run.strain.duration() / run.dt - 1e-9));
}

Step auto_output_every(const ShearRun& run) {
  const auto& segments = run.strain.segments();
  double shortest_period = 0.0;
  bool one_frequency = true;
  for (const StrainSegment& s : segments) {
    if (s.shape != StrainShape::cosine) continue;
    if (shortest_period > 0.0 && s.period() != shortest_period) one_frequency = false;
    shortest_period = shortest_period > 0.0 ? std::min(shortest_period, s.period()) : s.period();
  }
  if (shortest_period > 0.0) {
    const double rows_per_cycle = one_frequency ? 1000.0 : 200.0;
    const double steps_per_cycle = shortest_period / run.dt;
    return std::max<Step>(1, static_cast<Step>(std::llround(steps_per_cycle / rows_per_cycle)));
  }
  const double steps = static_cast<double>(total_steps(run));
  double every = steps / 2000.0;
  for (const StrainSegment& s : segments) {
    if (s.rate > 0.0) every = std::min(every, 1e-3 / (s.rate * run.dt));
  }
  return std::max<Step>(1, static_cast<Step>(std::llround(every)));
}

OutputRow protocol_row(const StrainProtocol& strain, Step n, double dt) {
  OutputRow row;
  row.step = n;
  row.t = time_at(n, dt);
  row.gamma = strain.strain(row.t);
  row.gamma_dot = strain.strain_rate(row.t);
  row.cycle = strain.cycle(row.t);
  row.transient = strain.transient(row.t);
  return row;
}

template <int D>
StabilityCheck check_stability(Simulation<D>& simulation, const ShearRun& run, Step n,
                               std::vector<double>* warm_start, bool recheck) {
  const Particles<D>& particles = simulation.particles;
  // The step sets the time and the image shifts again before it uses them.
  simulation.boundary.set_time(time_at(n, run.dt));
  simulation.list.update_images(simulation.boundary);
  StabilityCheck check;
  check.checked = true;
  // A list due for a rebuild may miss contacts: fewer contacts only lower L's eigenvalues, so
  // the lower bound holds, the upper one not.
  check.upper_bound_valid = !simulation.list.needs_rebuild();
  // Each contact's stiffness and damping are the law's mode_scale() times its mode weight
  // (contact/contact_record.hpp), which weighs the contact in L (integrate/stability.hpp).
  const contact::ModeScale scale = contact::with_law(simulation.law(), [&](const auto& law) {
    ContactSet<D> contacts;
    std::array<std::vector<double>, D> scratch;
    MutableArrays<D> acceleration;
    for (int d = 0; d < D; ++d) {
      scratch[d].resize(particles.size());
      acceleration[d] = scratch[d].data();
    }
    contacts.find_and_apply_at_rest(particles, simulation.list, contact::normal_part(law),
                                    acceleration);
    scratch = {};
    const auto weight = [&](std::uint32_t i, std::uint32_t j, double overlap) {
      contact::ContactRecord record;
      record.overlap = overlap;
      record.radius_i = particles.radius[i];
      record.radius_j = particles.radius[j];
      record.distance = record.radius_i + record.radius_j - overlap;
      return law.mode_weight(record);
    };
    check.spectrum =
        recheck ? contact_spectrum<D>(particles.size(), contacts, weight, 50, 1e-3, warm_start)
                : contact_spectrum<D>(particles.size(), contacts, weight, 300, 1e-6, warm_start);
    if constexpr (contact::is_frictional_v<std::decay_t<decltype(law)>>) {
      // The normal modes alone do not decide a frictional step
      // (integrate/frictional_stability.hpp).
      const auto linearised = LinearisedFrictionalStep<D>::of(particles, contacts, weight);
      FrictionalScheme scheme{run.dt, law.mode_scale(), law.tangential_mode_scale(),
                              static_cast<int>(run.velocity_corrections)};
      check.frictional = true;
      // From rest at every check: a state kept from the last one would sit on other grains
      // (the list's builds reorder them) and on a network that has changed.
      const int steps =
          std::max(4, recheck ? std::min(kFrictionalRecheckSteps, run.frictional_check_steps)
                              : run.frictional_check_steps);
      check.frictional_growth = linearised.growth_per_step(scheme, steps);
      if (check.frictional_amplified() && !recheck) {
        check.frictional_stable_corrections = StabilityCheck::kNoneStable;
        for (int corrections = scheme.corrections + 1; corrections <= 8; ++corrections) {
          scheme.corrections = corrections;
          if (linearised.growth_per_step(scheme, steps) <= kFrictionalAmplified) {
            check.frictional_stable_corrections = corrections;
            break;
          }
        }
      }
    }
    return law.mode_scale();
  });
  const double mass = particles.mass;
  check.eigenvalue_limit = stable_eigenvalue_limit(run.dt, scale.stiffness, scale.damping, mass,
                                                   run.velocity_corrections);
  const double damping_dt_per_eigenvalue = scale.damping * run.dt / mass;
  check.damping_dt_lower = damping_dt_per_eigenvalue * check.spectrum.lower;
  check.damping_dt_upper = damping_dt_per_eigenvalue * check.spectrum.upper;
  check.damping_dt_limit = damping_dt_per_eigenvalue * check.eigenvalue_limit;
  check.damping_dt_limit_one_correction =
      damping_dt_per_eigenvalue *
      stable_eigenvalue_limit(run.dt, scale.stiffness, scale.damping, mass, 1);
  check.largest_stable_dt = largest_stable_dt(check.spectrum.lower, scale.stiffness, scale.damping,
                                              mass, run.velocity_corrections);
  return check;
}

namespace {

const std::atomic<int> kNeverStop{0};

}  // namespace

template <int D>
RunStats run_shear(Packing<D> packing, const ShearRun& run, const RunDuties<D>& duties,
                   const std::atomic<int>* stop_flag, const Restore<D>& restore) {
  const StrainProtocol& strain = run.strain;
  LeesEdwards<D> boundary(
      packing.box, [strain](double t) { return strain.strain(t); },
      [strain](double t) { return strain.strain_rate(t); });
  Simulation<D> simulation(std::move(packing.particles), std::move(boundary), run.law, run.dt,
                           run.skin, run.velocity_corrections);
  RunState state;
  if (restore) restore(simulation, state);
  RunStats stats;
  stats.steps = total_steps(run);
  stats.first_step = state.step;
  RunContext<D> context{simulation,
                        run,
                        state,
                        stats,
                        stats.steps,
                        state.step,
                        state.wall_time_s,
                        std::chrono::steady_clock::now()};
  const std::atomic<int>& stop = stop_flag != nullptr ? *stop_flag : kNeverStop;
  auto next_visit = [&](Step n) {
    Step next = stats.steps;
    for (const auto& duty : duties) next = std::min(next, duty->next_boundary(n));
    return std::max(next, n);
  };
  for (const auto& duty : duties) duty->begin(context);
  context.start = std::chrono::steady_clock::now();
  ContactScratch contact_scratch;
  Step n = state.step;
  Step next = next_visit(n);
  // The one dispatch on the contact law: the loop steps the law's own integrator.
  simulation.with_integrator([&](auto& integrator) {
    Particles<D>& particles = simulation.particles;
    while (true) {
      if (n == next || stop.load(std::memory_order_relaxed) != 0) {
        for (const auto& duty : duties) duty->at_boundary(context, n);
        if (n >= stats.steps) break;
        if (context.stop_requested) {
          stats.interrupted = true;
          break;
        }
        next = next_visit(n + 1);
      }
      if (n % run.output_every != 0) {
        integrator.step(particles, simulation.boundary, simulation.list, n);
      } else {
        OutputRow row = protocol_row(strain, n, run.dt);
        integrator.step(particles, simulation.boundary, simulation.list, n,
                        &simulation.observables);
        row.stress = simulation.observed();
        row.network = analyse_contacts<D>(particles.size(), integrator.contacts(), contact_scratch,
                                          stable_contacts<D>(integrator.law()));
        for (const auto& duty : duties) duty->on_row(context, row);
      }
      ++n;
    }
  });
  stats.last_step = n;
  for (const auto& duty : duties) duty->finish(context, n);
  stats.wall_time_s = context.wall_time_s();
  stats.neighbor_builds = simulation.list.builds();
  return stats;
}

template RunStats run_shear<2>(Packing<2>, const ShearRun&, const RunDuties<2>&,
                               const std::atomic<int>*, const Restore<2>&);
template RunStats run_shear<3>(Packing<3>, const ShearRun&, const RunDuties<3>&,
                               const std::atomic<int>*, const Restore<3>&);
template StabilityCheck check_stability<2>(Simulation<2>&, const ShearRun&, Step,
                                           std::vector<double>*, bool);
template StabilityCheck check_stability<3>(Simulation<3>&, const ShearRun&, Step,
                                           std::vector<double>*, bool);

}  // namespace granrheo::protocol
