// Microbenchmarks of the engine on the paper's system: Google Benchmark, machine-readable with
// --benchmark_format=json (or --benchmark_out=FILE --benchmark_out_format=json); the counters
// below are in the JSON as fields of each benchmark. Times and rates are wall-clock.
//
// Systems: Spheres = N = 4000 spheres at phi = 0.67, Disks = N = 4000 disks at phi = 0.87
// (diameters 0.7, 0.8, 0.9, 1.0; k = eta = 1, dt = 0.2, skin 0.3; gamma0 = 1, omega = 1e-2).
// The packing is prepared once per system (FIRE to 1e-8, not timed).
//
//   BM_<System>                     one whole step of oscillatory shear (rebuild when due,
//                                   predictor, force evaluations, SLLOD kick and drift), from
//                                   t = 0; counters particle_steps_per_s, builds_per_1000_steps.
//                                   MinTime 3 s (about one cycle): the rebuild rate depends on
//                                   where in the cycle the steps lie.
//   BM_<System>ObservedStep         the same step with the observables of an output row
//                                   (step_observed: stress sums, contacts), from t = 0.
//   BM_<System>StepAtRest           the step in a fixed periodic box on the packing at rest:
//                                   everything but neighbor rebuilds (builds_per_1000_steps = 0).
//   BM_<System>ContactForces        one force evaluation alone (compute_contact_forces with a
//                                   kept ContactSet: find the contacts, apply the forces; no
//                                   observables) on the prepared packing with its built list;
//                                   counters particles_per_s, list_entries_per_s,
//                                   list_entries_per_grain, seconds_per_entry.
//   BM_<System>ContactForcesObserved  the pair loop of an output step (with observables).
//   BM_<System>NeighborBuild        VerletList::build alone (wrap, cell sort, list fill);
//                                   counters particles_per_s, list_entries_per_grain.
//   BM_<System>BareLoopAtRest       the limit loop: one spring-dashpot evaluation over a frozen
//                                   half list (i, j and the image shift stored per pair, the
//                                   contact test as a branch) plus a leapfrog kick and drift; no
//                                   SLLOD, stress, rebuilds or velocity correction; on the
//                                   packing at rest, where every step has the same contacts and
//                                   the branch predictor learns them. particle_steps_per_s.
//   BM_<System>BareLoopBranchFree   the same with every entry's square root and the force masked
//                                   by the contact test: what a sheared run, whose contacts
//                                   change, can expect of such a loop.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/strain_protocol.hpp"
#include "protocol/preparation.hpp"
#include "protocol/simulation.hpp"

namespace {

using namespace granrheo;

constexpr double kDt = 0.2;
constexpr double kSkin = 0.3;

template <int D>
const protocol::Packing<D>& packing(std::int64_t n, double phi) {
  static std::map<std::pair<std::int64_t, double>, protocol::Packing<D>> cache;
  auto key = std::make_pair(n, phi);
  auto found = cache.find(key);
  if (found == cache.end()) {
    protocol::PackingSpec spec;
    spec.diameters = {0.7, 0.8, 0.9, 1.0};
    spec.counts.assign(4, n / 4);
    spec.phi = phi;
    spec.fire.force_tolerance = 1e-8;
    found = cache.emplace(key, protocol::prepare_packing<D>(spec)).first;
  }
  return found->second;
}

template <int D>
LeesEdwards<D> sheared_boundary(const Box<D>& box) {
  const StrainProtocol strain = StrainProtocol::oscillatory(1.0, 1e-2);
  return LeesEdwards<D>(
      box, [strain](double t) { return strain.strain(t); },
      [strain](double t) { return strain.strain_rate(t); });
}

// The paper's sample: grains, boundary and list built, at t = 0.
template <int D>
protocol::Simulation<D> paper_simulation(const protocol::Packing<D>& prepared,
                                         LeesEdwards<D> boundary) {
  return protocol::Simulation<D>(prepared.particles, std::move(boundary),
                                 contact::spring_dashpot(1.0, 1.0), kDt, kSkin);
}

void set_step_counters(benchmark::State& state, std::int64_t n, Step steps, std::int64_t builds) {
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps * n), benchmark::Counter::kIsRate);
  state.counters["builds_per_1000_steps"] =
      1000.0 * static_cast<double>(builds) / static_cast<double>(std::max<Step>(1, steps));
}

template <int D>
void BM_OscillatoryStep(benchmark::State& state, double phi, bool observed) {
  const std::int64_t n = state.range(0);
  const protocol::Packing<D>& prepared = packing<D>(n, phi);
  protocol::Simulation<D> simulation =
      paper_simulation(prepared, sheared_boundary<D>(prepared.box));
  const std::int64_t builds_before = simulation.list.builds();
  Step step = 0;
  for (auto _ : state) {
    if (observed) {
      benchmark::DoNotOptimize(simulation.step_observed(step++));
    } else {
      simulation.step(step++);
    }
  }
  set_step_counters(state, n, step, simulation.list.builds() - builds_before);
}

template <int D>
void BM_StepAtRest(benchmark::State& state, double phi) {
  const std::int64_t n = state.range(0);
  const protocol::Packing<D>& prepared = packing<D>(n, phi);
  protocol::Simulation<D> simulation =
      paper_simulation(prepared, LeesEdwards<D>::periodic(prepared.box));
  const std::int64_t builds_before = simulation.list.builds();
  Step step = 0;
  for (auto _ : state) simulation.step(step++);
  set_step_counters(state, n, step, simulation.list.builds() - builds_before);
}

template <int D, bool Observe>
void BM_ContactForces(benchmark::State& state, double phi) {
  const std::int64_t n = state.range(0);
  protocol::Simulation<D> simulation =
      paper_simulation(packing<D>(n, phi), sheared_boundary<D>(packing<D>(n, phi).box));
  Particles<D>& grains = simulation.particles;
  ConstArrays<D> velocity;
  MutableArrays<D> acceleration;
  for (int d = 0; d < D; ++d) {
    velocity[d] = grains.velocity[d].data();
    acceleration[d] = grains.acceleration[d].data();
  }
  StepObservables observables;
  ContactSet<D> contacts;  // the caller's scratch, kept between calls as the integrator keeps it
  const double strain_rate = simulation.boundary.strain_rate();
  const auto& law = std::get<contact::SpringDashpot>(simulation.law());
  for (auto _ : state) {
    compute_contact_forces<Observe>(grains, velocity, simulation.list, strain_rate, law,
                                    acceleration, Observe ? &observables : nullptr, contacts);
    benchmark::ClobberMemory();
  }
  const double iterations = static_cast<double>(state.iterations());
  const double entries = static_cast<double>(simulation.list.pair_entries());
  state.counters["particles_per_s"] =
      benchmark::Counter(iterations * static_cast<double>(n), benchmark::Counter::kIsRate);
  state.counters["list_entries_per_s"] =
      benchmark::Counter(iterations * entries, benchmark::Counter::kIsRate);
  state.counters["seconds_per_entry"] = benchmark::Counter(
      iterations * entries, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["list_entries_per_grain"] = entries / static_cast<double>(n);
}

template <int D>
void BM_NeighborBuild(benchmark::State& state, double phi) {
  const std::int64_t n = state.range(0);
  const protocol::Packing<D>& prepared = packing<D>(n, phi);
  Particles<D> grains = prepared.particles;
  const LeesEdwards<D> boundary = sheared_boundary<D>(prepared.box);
  VerletList<D> list(2.0 * grains.max_radius(), kSkin);
  for (auto _ : state) {
    list.build(grains, boundary);
    benchmark::ClobberMemory();
  }
  state.counters["particles_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(n),
                         benchmark::Counter::kIsRate);
  state.counters["list_entries_per_grain"] =
      static_cast<double>(list.pair_entries()) / static_cast<double>(n);
}

// The frozen half list of the bare loop: per pair i, j and the image shift r_i - r_j - shift.
template <int D>
struct FrozenPairs {
  std::vector<std::uint32_t> first, second;
  std::array<std::vector<double>, D> shift;
};

template <int D>
FrozenPairs<D> freeze_pairs(const protocol::Simulation<D>& simulation) {
  FrozenPairs<D> pairs;
  const VerletList<D>& list = simulation.list;
  for (std::size_t i = 0; i < simulation.particles.size(); ++i) {
    for (std::uint32_t entry = list.offsets()[i]; entry < list.offsets()[i + 1]; ++entry) {
      pairs.first.push_back(static_cast<std::uint32_t>(i));
      pairs.second.push_back(list.neighbors()[entry]);
      for (int d = 0; d < D; ++d) {
        pairs.shift[d].push_back(list.image_shifts()[d][list.images()[entry]]);
      }
    }
  }
  return pairs;
}

template <int D, bool Branch>
void BM_BareLoop(benchmark::State& state, double phi) {
  const std::int64_t n = state.range(0);
  const protocol::Packing<D>& prepared = packing<D>(n, phi);
  protocol::Simulation<D> simulation =
      paper_simulation(prepared, LeesEdwards<D>::periodic(prepared.box));
  const FrozenPairs<D> pairs = freeze_pairs(simulation);
  Particles<D>& grains = simulation.particles;
  const double k = 1.0, eta = 1.0;
  const std::size_t count = grains.size();
  const std::size_t entries = pairs.first.size();
  const double* radius = grains.radius.data();
  Step steps = 0;
  for (auto _ : state) {
    for (int d = 0; d < D; ++d)
      std::fill(grains.acceleration[d].begin(), grains.acceleration[d].end(), 0.0);
    for (std::size_t p = 0; p < entries; ++p) {
      const std::uint32_t i = pairs.first[p], j = pairs.second[p];
      std::array<double, D> separation;
      double squared = 0.0;
      for (int d = 0; d < D; ++d) {
        separation[d] = grains.position[d][i] - grains.position[d][j] - pairs.shift[d][p];
        squared += separation[d] * separation[d];
      }
      const double contact = radius[i] + radius[j];
      const bool touching = squared < contact * contact;
      if constexpr (Branch) {
        if (!touching) continue;
      }
      const double distance = std::sqrt(squared);
      double normal_velocity = 0.0;
      for (int d = 0; d < D; ++d) {
        normal_velocity += (grains.velocity[d][i] - grains.velocity[d][j]) * separation[d];
      }
      normal_velocity /= distance;
      // paper eqs. (1)-(2), with m = 1; masked to zero for a pair out of contact.
      double magnitude = (k * (contact - distance) - eta * normal_velocity) / distance;
      if constexpr (!Branch) magnitude = touching ? magnitude : 0.0;
      for (int d = 0; d < D; ++d) {
        grains.acceleration[d][i] += magnitude * separation[d];
        grains.acceleration[d][j] -= magnitude * separation[d];
      }
    }
    for (std::size_t i = 0; i < count; ++i) {
      for (int d = 0; d < D; ++d) {
        grains.velocity[d][i] += kDt * grains.acceleration[d][i];
        grains.position[d][i] += kDt * grains.velocity[d][i];
      }
    }
    ++steps;
    benchmark::ClobberMemory();
  }
  set_step_counters(state, n, steps, 0);
}

template <int D>
void register_system(const std::string& system, double phi, std::int64_t n) {
  auto add = [&](const std::string& name, auto&& function) {
    return benchmark::RegisterBenchmark(("BM_" + system + name).c_str(), function)
        ->Arg(n)
        ->Unit(benchmark::kMicrosecond)
        // Wall-clock time for the timings and the rates: the CPU time Google Benchmark would
        // use is the main thread's, which leaves the other OpenMP threads out.
        ->UseRealTime();
  };
  add("", [phi](benchmark::State& state) {
    BM_OscillatoryStep<D>(state, phi, false);
  })->MinTime(3.0);
  add("ObservedStep", [phi](benchmark::State& state) {
    BM_OscillatoryStep<D>(state, phi, true);
  })->MinTime(3.0);
  add("StepAtRest", [phi](benchmark::State& state) { BM_StepAtRest<D>(state, phi); });
  add("ContactForces", [phi](benchmark::State& state) { BM_ContactForces<D, false>(state, phi); });
  add("ContactForcesObserved",
      [phi](benchmark::State& state) { BM_ContactForces<D, true>(state, phi); });
  add("NeighborBuild", [phi](benchmark::State& state) { BM_NeighborBuild<D>(state, phi); });
  add("BareLoopAtRest", [phi](benchmark::State& state) { BM_BareLoop<D, true>(state, phi); });
  add("BareLoopBranchFree", [phi](benchmark::State& state) { BM_BareLoop<D, false>(state, phi); });
}

}  // namespace

int main(int argc, char** argv) {
  register_system<3>("Spheres", 0.67, 4000);
  register_system<2>("Disks", 0.87, 4000);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
