#include "io/checkpoint.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <string_view>

#include "io/packing_file.hpp"
#include "io/tagged_file.hpp"

namespace granrheo::io {

namespace {

constexpr FileFormat kFormat{"GRRHCKPT", kCheckpointFormatVersion, kCheckpointHeaderBytes,
                             "granrheo checkpoint"};

using Reader = FieldReader<CheckpointError>;

std::string_view payload_of(const CheckpointImage& image) {
  return file_payload(kFormat, image.bytes);
}

template <int D>
void check_sample(const CheckpointImage& image, const SampleCheckpoint& sample,
                  const Particles<D>& particles) {
  auto fail = [&](const std::string& what) {
    throw CheckpointError(fmt::format("{}: inconsistent contents: {}", image.name, what));
  };
  if (sample.run.step != image.header.step) fail("the step differs from the header's");
  if (sample.rows < 0 || sample.timeseries.bytes < 0 || sample.trajectory.bytes < 0) {
    fail("negative row count or file length");
  }
  if (sample.box_length.size() != static_cast<std::size_t>(D)) fail("the box has no D edges");
  for (double edge : sample.box_length) {
    if (!std::isfinite(edge) || edge <= 0.0) fail("a box edge is not positive");
  }
  if (const std::string problem = grains_problem(particles); !problem.empty()) fail(problem);
  if (particles.rotates()) {
    for (int a = 0; a < Particles<D>::kSpinComponents; ++a) {
      if (particles.spin[a].size() != particles.size() ||
          particles.spin_acceleration[a].size() != particles.size()) {
        fail("not one spin per grain");
      }
      for (std::size_t i = 0; i < particles.size(); ++i) {
        if (!std::isfinite(particles.spin[a][i]) ||
            !std::isfinite(particles.spin_acceleration[a][i])) {
          fail("a spin is not finite");
        }
      }
    }
  }
}

template <int D>
void check_list(const CheckpointImage& image, std::size_t n, VerletList<D>& list) {
  auto fail = [&](const std::string& what) {
    throw CheckpointError(fmt::format("{}: inconsistent neighbor list: {}", image.name, what));
  };
  const auto& offsets = list.offsets();
  if (offsets.size() != n + 1 || offsets.front() != 0) fail("offsets do not match the grains");
  for (std::size_t i = 0; i < n; ++i) {
    if (offsets[i + 1] < offsets[i]) fail("offsets decrease");
  }
  if (offsets.back() != list.neighbors().size() ||
      list.images().size() != list.neighbors().size()) {
    fail("offsets do not match the entries");
  }
  // The half list holds i < j < n in row i (VerletList::collect_row); the pair loops add each
  // contact to both grains and the rattler analysis fills i's partners in one run on that basis.
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t entry = offsets[i]; entry < offsets[i + 1]; ++entry) {
      const std::uint32_t j = list.neighbors()[entry];
      if (j >= n) fail("a neighbor index is out of range");
      if (j <= i) fail("a neighbor is not above its row");
    }
  }
  for (std::uint8_t code : list.images()) {
    if (code >= VerletList<D>::kImageCodes) fail("an image code is out of range");
  }
  for (const auto& displacement : list.displacement_arrays()) {
    if (displacement.size() != n) fail("the displacement arrays do not match the grains");
  }
  // The task layout of VerletList::split_tasks: rows 0 .. n in order, one task or an even
  // number of at least four.
  const auto& tasks = list.task_begin();
  const std::size_t task_count = tasks.empty() ? 0 : tasks.size() - 1;
  if (task_count == 0 || tasks.front() != 0 || tasks.back() != n) {
    fail("the tasks do not cover the grains");
  }
  for (std::size_t t = 0; t < task_count; ++t) {
    if (tasks[t + 1] < tasks[t]) fail("the tasks are out of order");
  }
  if (task_count != 1 && (task_count < 4 || task_count % 2 != 0)) {
    fail("the task count is not one the list makes");
  }
}

}  // namespace

std::uint64_t config_hash(const Config& config) {
  Config physics = config;
  physics.output.dir.clear();
  physics.output.checkpoint_every = 0;
  physics.output.checkpoint_interval_s = 0.0;
  return fnv1a(to_toml(physics));
}

namespace {

template <int D>
std::string encode(std::uint64_t config_hash, SampleCheckpoint& sample, Particles<D>& particles,
                   VerletList<D>& list, protocol::Simulation<D>* simulation) {
  std::string bytes = begin_file(kFormat, static_cast<std::uint32_t>(D),
                                 {config_hash, static_cast<std::uint64_t>(sample.run.step)});
  FieldWriter writer(bytes);
  visit_checkpoint<FieldWriter, D>(writer, sample, particles, list);
  if (simulation != nullptr && particles.rotates()) {
    simulation->with_integrator(
        [&](auto& integrator) { visit_friction(writer, particles, integrator); });
  }
  finish_file(kFormat, bytes);
  return bytes;
}

}  // namespace

template <int D>
std::string encode_checkpoint(std::uint64_t config_hash, SampleCheckpoint& sample,
                              protocol::Simulation<D>& simulation) {
  return encode<D>(config_hash, sample, simulation.particles, simulation.list, &simulation);
}

template <int D>
std::string encode_checkpoint(std::uint64_t config_hash, SampleCheckpoint& sample,
                              Particles<D>& particles, VerletList<D>& list) {
  if (particles.rotates()) {
    throw std::invalid_argument("a rotating state's checkpoint needs its simulation");
  }
  return encode<D>(config_hash, sample, particles, list, nullptr);
}

CheckpointImage parse_checkpoint(std::string bytes, const std::string& name) {
  check_file<CheckpointError>(kFormat, bytes, name);
  CheckpointImage image;
  image.header.version = kCheckpointFormatVersion;
  image.header.dimension = file_dimension(bytes);
  image.header.config_hash = file_word(bytes, 0);
  image.header.step = static_cast<Step>(file_word(bytes, 1));
  image.bytes = std::move(bytes);
  image.name = name;
  return image;
}

CheckpointImage load_checkpoint(const std::string& path) {
  std::string bytes;
  try {
    bytes = read_whole_file(path);
  } catch (const OutputError& error) {
    throw CheckpointError(error.what());
  }
  return parse_checkpoint(std::move(bytes), path);
}

void check_checkpoint_config(const CheckpointImage& image, const Config& config) {
  if (image.header.dimension != static_cast<std::uint32_t>(config.system.dimension)) {
    throw CheckpointError(fmt::format("{}: written for a {}D run, the config is {}D", image.name,
                                      image.header.dimension, config.system.dimension));
  }
  const std::uint64_t expected = config_hash(config);
  if (image.header.config_hash != expected) {
    throw CheckpointError(fmt::format(
        "{}: written for another config (hash {:016x}, this config's is {:016x}): a key that "
        "decides the physics or the outputs differs from the checkpointed run's",
        image.name, image.header.config_hash, expected));
  }
}

template <int D>
void read_checkpoint(const CheckpointImage& image, SampleCheckpoint& sample,
                     Particles<D>& particles, VerletList<D>& list,
                     protocol::Simulation<D>* simulation) {
  if (image.header.dimension != static_cast<std::uint32_t>(D)) {
    throw CheckpointError(fmt::format("{}: written for a {}D run, read as {}D", image.name,
                                      image.header.dimension, D));
  }
  Reader reader(payload_of(image), image.name);
  visit_checkpoint<Reader, D>(reader, sample, particles, list);
  const bool rotating = simulation != nullptr && simulation->particles.rotates();
  if (reader.left() > 0 && simulation == nullptr) {
    // The first pass: the spins into the grains, the history checked and dropped (both
    // frictional laws keep the same history).
    SllodLeapfrog<D, contact::LinearFriction> scratch(1.0, contact::LinearFriction{}, 0);
    visit_friction(reader, particles, scratch);
    if (!scratch.state_fits(list)) reader.fail("the contact history does not fit the list");
  } else if (reader.left() > 0 && rotating) {
    simulation->with_integrator([&](auto& integrator) {
      visit_friction(reader, particles, integrator);
      if (!integrator.state_fits(list)) reader.fail("the contact history does not fit the list");
    });
  } else if (rotating) {
    reader.fail("no spins or contact history: written by a frictionless run");
  }
  reader.finish();
  check_sample<D>(image, sample, particles);
  check_list<D>(image, particles.size(), list);
}

template <int D>
protocol::Packing<D> checkpoint_packing(const CheckpointImage& image, SampleCheckpoint& sample) {
  // The whole payload is read and checked; the list read here is dropped, since a list can only
  // be restored into the simulation that will use it.
  protocol::Packing<D> packing;
  VerletList<D> list(0.0, 0.0);
  read_checkpoint<D>(image, sample, packing.particles, list);
  for (int d = 0; d < D; ++d)
    packing.box.length[d] = sample.box_length[static_cast<std::size_t>(d)];
  packing.relaxation = sample.relaxation;
  // A packing read from a LAMMPS data file came without a FIRE result and was checkpointed with
  // the zero one; FIRE itself reports convergence or at least one iteration.
  packing.has_relaxation = sample.relaxation.iterations > 0 || sample.relaxation.converged;
  return packing;
}

template <int D>
void restore_checkpoint(const CheckpointImage& image, protocol::Simulation<D>& simulation,
                        SampleCheckpoint& sample) {
  read_checkpoint<D>(image, sample, simulation.particles, simulation.list, &simulation);
}

template std::string encode_checkpoint<2>(std::uint64_t, SampleCheckpoint&,
                                          protocol::Simulation<2>&);
template std::string encode_checkpoint<2>(std::uint64_t, SampleCheckpoint&, Particles<2>&,
                                          VerletList<2>&);
template std::string encode_checkpoint<3>(std::uint64_t, SampleCheckpoint&, Particles<3>&,
                                          VerletList<3>&);
template std::string encode_checkpoint<3>(std::uint64_t, SampleCheckpoint&,
                                          protocol::Simulation<3>&);
template void read_checkpoint<2>(const CheckpointImage&, SampleCheckpoint&, Particles<2>&,
                                 VerletList<2>&, protocol::Simulation<2>*);
template void read_checkpoint<3>(const CheckpointImage&, SampleCheckpoint&, Particles<3>&,
                                 VerletList<3>&, protocol::Simulation<3>*);
template protocol::Packing<2> checkpoint_packing<2>(const CheckpointImage&, SampleCheckpoint&);
template protocol::Packing<3> checkpoint_packing<3>(const CheckpointImage&, SampleCheckpoint&);
template void restore_checkpoint<2>(const CheckpointImage&, protocol::Simulation<2>&,
                                    SampleCheckpoint&);
template void restore_checkpoint<3>(const CheckpointImage&, protocol::Simulation<3>&,
                                    SampleCheckpoint&);

}  // namespace granrheo::io
