// Whole-run throughput and memory for one system size: prepares a jammed packing of N grains
// (the paper's mixture 0.7, 0.8, 0.9, 1.0 in equal numbers; 3D phi = 0.67, 2D phi = 0.87 by
// default), shears it with gamma0 = 1, omega = 1e-2 (k = eta = 1, dt = 0.2, skin 0.3) for
// --steps steps through protocol::run_shear, the driver `granrheo run` uses (neighbor
// rebuilds, SLLOD, the velocity correction, and the stress and contact analysis of every output
// row, every auto_output_every = 3 steps unless --output-every says otherwise), and prints one
// JSON line.
//
// Large N: the packing is a jammed packing of at most --max-cell grains copied k times along
// every edge (bench/tiled_packing.hpp); "tiled_max_force" is the largest net force on a grain of
// the tiled packing, which stays at FIRE's residual.
//
// Memory: "peak_rss_bytes" is getrusage's ru_maxrss of the whole process;
// "run_rss_growth_bytes" is that peak minus the resident size just before the run, when the
// prepared packing is already in memory: the engine's own arrays (neighbor list, cell bins,
// velocity predictor, observables), when the run's peak is the process's peak (true for tiled
// packings, whose FIRE runs on the small cell).
#include <fmt/format.h>
#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <utility>

#include "contact/normal_contact.hpp"
#include "integrate/contact_forces.hpp"
#include "neighbor/verlet_list.hpp"
#include "protocol/duties.hpp"
#include "protocol/preparation.hpp"
#include "protocol/run_driver.hpp"
#include "space/lees_edwards.hpp"
#include "tiled_packing.hpp"

namespace {

using namespace granrheo;

struct Options {
  int dimension = 3;
  std::int64_t n = 4000;
  std::int64_t steps = 1000;
  int repeats = 1;
  int threads = 0;
  double phi = 0.0;  // 0: 0.67 in 3D, 0.87 in 2D
  std::int64_t max_cell = 4000;
  double force_tolerance = 1e-10;
  std::uint64_t seed = 1;
  std::int64_t output_every = 0;  // 0: auto_output_every(run), about 1000 rows per cycle
};

std::int64_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::int64_t size_pages = 0, resident_pages = 0;
  statm >> size_pages >> resident_pages;
  return resident_pages * static_cast<std::int64_t>(sysconf(_SC_PAGESIZE));
}

std::int64_t peak_resident_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<std::int64_t>(usage.ru_maxrss) * 1024;  // Linux: kilobytes
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Largest net contact force on a grain of the packing at rest (one neighbor build, one force
// evaluation). The build reorders the grains, which changes nothing for the run.
template <int D>
double max_net_force(protocol::Packing<D>& packing, double k, double skin) {
  Particles<D>& grains = packing.particles;
  const auto boundary = LeesEdwards<D>::periodic(packing.box);
  VerletList<D> list(2.0 * grains.max_radius(), skin);
  list.build(grains, boundary);
  std::array<std::vector<double>, D> zero_velocity;
  ConstArrays<D> velocity;
  MutableArrays<D> force;
  for (int d = 0; d < D; ++d) {
    zero_velocity[d].assign(grains.size(), 0.0);
    velocity[d] = zero_velocity[d].data();
    force[d] = grains.acceleration[d].data();
  }
  compute_contact_forces<false>(grains, velocity, list, 0.0, contact::spring_dashpot(k, 0.0), force,
                                nullptr);
  double largest_squared = 0.0;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    double squared = 0.0;
    for (int d = 0; d < D; ++d) squared += force[d][i] * force[d][i];
    largest_squared = std::max(largest_squared, squared);
  }
  for (int d = 0; d < D; ++d)
    std::fill(grains.acceleration[d].begin(), grains.acceleration[d].end(), 0.0);
  return std::sqrt(largest_squared) * grains.mass;
}

template <int D>
nlohmann::json run_benchmark(const Options& options) {
  const double phi = options.phi > 0.0 ? options.phi : (D == 3 ? 0.67 : 0.87);
  const std::vector<double> diameters = {0.7, 0.8, 0.9, 1.0};
  const bench::Tiling tiling = bench::plan_tiling(options.n, D, options.max_cell,
                                                  static_cast<std::int64_t>(diameters.size()));
  protocol::PackingSpec spec;
  spec.diameters = diameters;
  spec.counts.assign(diameters.size(),
                     tiling.cell_grains / static_cast<std::int64_t>(diameters.size()));
  spec.phi = phi;
  spec.seed = options.seed;
  spec.fire.force_tolerance = options.force_tolerance;

  const auto preparation_start = std::chrono::steady_clock::now();
  protocol::Packing<D> cell = protocol::prepare_packing<D>(spec);
  const double fire_s = seconds_since(preparation_start);
  protocol::Packing<D> packing = tiling.copies_per_edge == 1
                                     ? std::move(cell)
                                     : bench::tile_packing(cell, tiling.copies_per_edge);
  cell = {};
  const double tiled_max_force = max_net_force(packing, spec.k, spec.skin);
  const double preparation_s = seconds_since(preparation_start);

  protocol::ShearRun run;
  run.dt = 0.2;
  run.law = contact::spring_dashpot(1.0, 1.0);
  run.skin = 0.3;
  // total_steps rounds the cycles up to whole steps: half a step short gives exactly `steps`.
  const double omega = 1e-2;
  run.strain = StrainProtocol::oscillatory(
      1.0, omega,
      (static_cast<double>(options.steps) - 0.5) * run.dt * omega / (2.0 * std::numbers::pi));
  run.output_every =
      options.output_every > 0 ? options.output_every : protocol::auto_output_every(run);

  const protocol::FireResult relaxation = packing.relaxation;
  const std::int64_t resident_before_run = resident_bytes();
  double wall_s = 0.0;
  std::int64_t builds = 0;
  Step steps = 0;
  std::int64_t rows = 0;
  for (int repeat = 0; repeat < options.repeats; ++repeat) {
    protocol::Packing<D> sheared =
        repeat + 1 == options.repeats ? std::move(packing) : protocol::Packing<D>(packing);
    protocol::RunDuties<D> duties;
    duties.push_back(std::make_unique<protocol::BlowUpGuard<D>>());
    duties.push_back(
        std::make_unique<protocol::RowSink<D>>([&rows](const protocol::OutputRow&) { ++rows; }));
    const protocol::RunStats stats = protocol::run_shear<D>(std::move(sheared), run, duties);
    wall_s += stats.wall_time_s;
    builds += stats.neighbor_builds;
    steps += stats.steps;
  }
  const std::int64_t peak = peak_resident_bytes();
  const double n = static_cast<double>(options.n);
  const double particle_steps = static_cast<double>(steps) * n;
  nlohmann::json result;
  result["benchmark"] = "bench_scaling";
  result["dimension"] = D;
  result["n"] = options.n;
  result["phi"] = phi;
  result["threads"] = omp_get_max_threads();
  result["steps"] = steps / options.repeats;
  result["repeats"] = options.repeats;
  result["output_every"] = run.output_every;
  result["wall_s"] = wall_s;
  result["steps_per_s"] = static_cast<double>(steps) / wall_s;
  result["particle_steps_per_s"] = particle_steps / wall_s;
  result["neighbor_builds"] = builds;
  result["neighbor_builds_per_1000_steps"] =
      1000.0 * static_cast<double>(builds) / static_cast<double>(steps);
  // RunStats counts the build of the Simulation's constructor too, which is not timed.
  result["neighbor_rebuilds_per_1000_steps"] =
      1000.0 * static_cast<double>(builds - options.repeats) / static_cast<double>(steps);
  result["output_rows"] = rows;
  result["peak_rss_bytes"] = peak;
  result["bytes_per_grain"] = static_cast<double>(peak) / n;
  result["rss_before_run_bytes"] = resident_before_run;
  result["run_rss_growth_bytes"] = peak - resident_before_run;
  result["run_rss_growth_bytes_per_grain"] = static_cast<double>(peak - resident_before_run) / n;
  // position, velocity, acceleration per dimension, radius (doubles) and id (32 bits)
  result["particle_arrays_bytes_per_grain"] = (3 * D + 1) * 8 + 4;
  result["preparation_s"] = preparation_s;
  result["fire_s"] = fire_s;
  result["cell_grains"] = tiling.cell_grains;
  result["copies_per_edge"] = tiling.copies_per_edge;
  result["fire_iterations"] = relaxation.iterations;
  result["fire_max_force"] = relaxation.max_force;
  result["fire_converged"] = relaxation.converged;
  result["tiled_max_force"] = tiled_max_force;
  return result;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  CLI::App app{"bench_scaling: whole-run throughput and memory of one system size (one JSON line)"};
  app.add_option("--dimension", options.dimension, "2 (disks) or 3 (spheres)")
      ->check(CLI::IsMember({2, 3}));
  app.add_option("--n", options.n, "Grains (default 4000)")->check(CLI::PositiveNumber);
  app.add_option("--steps", options.steps, "Steps of shear from t = 0 (default 1000)")
      ->check(CLI::PositiveNumber);
  app.add_option("--repeats", options.repeats,
                 "Shear the same packing this many times from t = 0, timings summed (default 1)")
      ->check(CLI::PositiveNumber);
  app.add_option("--threads", options.threads, "OpenMP threads (default: OpenMP's)")
      ->check(CLI::PositiveNumber);
  app.add_option("--phi", options.phi, "Packing fraction (default 0.67 in 3D, 0.87 in 2D)")
      ->check(CLI::Range(0.01, 0.95));
  app.add_option("--max-cell", options.max_cell,
                 "Largest packing prepared by FIRE; larger N are tiled copies (default 4000)")
      ->check(CLI::PositiveNumber);
  app.add_option("--force-tolerance", options.force_tolerance,
                 "FIRE residual force (default 1e-10, the paper's preparation)")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", options.seed, "Packing seed (default 1)");
  app.add_option("--output-every", options.output_every,
                 "Steps between output rows (default: about 1000 rows per cycle, 3 steps)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  if (options.threads > 0) omp_set_num_threads(options.threads);
  try {
    const nlohmann::json result =
        options.dimension == 2 ? run_benchmark<2>(options) : run_benchmark<3>(options);
    std::cout << result.dump() << std::endl;
  } catch (const std::exception& error) {
    fmt::print(stderr, "bench_scaling: error: {}\n", error.what());
    return 1;
  }
  return 0;
}
