#include "io/checkpoint.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <string_view>
#include <type_traits>

namespace granrheo::io {

static_assert(std::endian::native == std::endian::little,
              "checkpoints are written in little-endian byte order");

namespace {

constexpr std::string_view kMagic = "GRRHCKPT";

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {
  using Element = T;
};

// Type codes in the field tags: a field read as another type is caught by its tag.
template <class T>
constexpr std::uint32_t type_code() {
  if constexpr (IsVector<T>::value) {
    return 0x100u | type_code<typename IsVector<T>::Element>();
  } else if constexpr (std::is_same_v<T, bool>) {
    return 1;
  } else if constexpr (std::is_floating_point_v<T>) {
    return 0x10u | static_cast<std::uint32_t>(sizeof(T));
  } else if constexpr (std::is_signed_v<T>) {
    return 0x20u | static_cast<std::uint32_t>(sizeof(T));
  } else {
    return 0x30u | static_cast<std::uint32_t>(sizeof(T));
  }
}

template <class T>
std::uint32_t field_tag(std::string_view name) {
  std::uint32_t hash = 2166136261u;  // FNV-1a 32
  for (const char c : name) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 16777619u;
  }
  return hash ^ (type_code<T>() << 20);
}

template <class T>
void append_raw(std::string& out, const T& value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

// Appends each field to a byte string.
class Writer {
 public:
  explicit Writer(std::string& out) : out_(out) {}

  template <class T>
  void operator()(std::string_view name, T& field) {
    append_raw(out_, field_tag<T>(name));
    if constexpr (IsVector<T>::value) {
      using Element = typename IsVector<T>::Element;
      append_raw(out_, static_cast<std::uint64_t>(field.size()));
      if (!field.empty()) {
        out_.append(reinterpret_cast<const char*>(field.data()), field.size() * sizeof(Element));
      }
    } else if constexpr (std::is_same_v<T, bool>) {
      append_raw(out_, static_cast<std::uint64_t>(field ? 1 : 0));
    } else {
      static_assert(sizeof(T) == 8, "scalars are 8 bytes");
      append_raw(out_, field);
    }
  }

 private:
  std::string& out_;
};

// Reads the fields back, checking every tag and length against the bytes that are left.
class Reader {
 public:
  Reader(std::string_view payload, const std::string& name) : payload_(payload), name_(name) {}

  template <class T>
  void operator()(std::string_view name, T& field) {
    const auto tag = take<std::uint32_t>(name);
    if (tag != field_tag<T>(name)) {
      fail(
          fmt::format("field '{}' expected at payload byte {}, another field found there: the "
                      "file has another layout (written by another granrheo version?)",
                      name, position_ - sizeof(tag)));
    }
    if constexpr (IsVector<T>::value) {
      using Element = typename IsVector<T>::Element;
      const auto count = take<std::uint64_t>(name);
      const std::size_t left = payload_.size() - position_;
      if (count > left / sizeof(Element)) {
        fail(
            fmt::format("field '{}' claims {} elements, but only {} bytes are left: truncated or "
                        "corrupted",
                        name, count, left));
      }
      field.resize(static_cast<std::size_t>(count));
      // An empty vector's data() may be null, which memcpy does not accept even for 0 bytes.
      if (!field.empty()) {
        std::memcpy(field.data(), payload_.data() + position_, field.size() * sizeof(Element));
      }
      position_ += field.size() * sizeof(Element);
    } else if constexpr (std::is_same_v<T, bool>) {
      const auto value = take<std::uint64_t>(name);
      if (value > 1) fail(fmt::format("field '{}' holds {}, not a truth value", name, value));
      field = value == 1;
    } else {
      field = take<T>(name);
    }
  }

  std::size_t left() const { return payload_.size() - position_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw CheckpointError(fmt::format("{}: {}", name_, what));
  }

 private:
  template <class T>
  T take(std::string_view field) {
    if (payload_.size() - position_ < sizeof(T)) {
      fail(fmt::format("truncated in field '{}' (payload byte {} of {})", field, position_,
                       payload_.size()));
    }
    T value;
    std::memcpy(&value, payload_.data() + position_, sizeof(T));
    position_ += sizeof(T);
    return value;
  }

  std::string_view payload_;
  std::size_t position_ = 0;
  const std::string& name_;
};

template <class T>
T read_at(std::string_view bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof(T));
  return value;
}

std::string_view payload_of(const CheckpointImage& image) {
  return std::string_view(image.bytes)
      .substr(kCheckpointHeaderBytes, image.bytes.size() - kCheckpointHeaderBytes - 8);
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
  const std::size_t n = particles.size();
  if (n == 0) fail("no grains");
  for (int d = 0; d < D; ++d) {
    if (particles.position[d].size() != n || particles.velocity[d].size() != n ||
        particles.acceleration[d].size() != n) {
      fail("the per-grain arrays differ in length");
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(particles.position[d][i])) fail("a grain position is not finite");
    }
  }
  if (particles.id.size() != n) fail("the per-grain arrays differ in length");
  for (double radius : particles.radius) {
    if (!std::isfinite(radius) || radius <= 0.0) fail("a grain radius is not positive");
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

template <int D>
std::string encode_checkpoint(std::uint64_t config_hash, SampleCheckpoint& sample,
                              Particles<D>& particles, VerletList<D>& list) {
  std::string bytes(kMagic);
  append_raw(bytes, kCheckpointFormatVersion);
  append_raw(bytes, static_cast<std::uint32_t>(D));
  append_raw(bytes, config_hash);
  append_raw(bytes, sample.run.step);
  append_raw(bytes, std::uint64_t{0});  // payload length, filled in below
  Writer writer(bytes);
  visit_checkpoint<Writer, D>(writer, sample, particles, list);
  const auto payload_bytes = static_cast<std::uint64_t>(bytes.size() - kCheckpointHeaderBytes);
  std::memcpy(bytes.data() + 32, &payload_bytes, sizeof(payload_bytes));
  append_raw(bytes, fnv1a(bytes));
  return bytes;
}

CheckpointImage parse_checkpoint(std::string bytes, const std::string& name) {
  auto fail = [&](const std::string& what) {
    throw CheckpointError(fmt::format("{}: {}", name, what));
  };
  if (bytes.size() < kMagic.size() || std::string_view(bytes).substr(0, kMagic.size()) != kMagic) {
    fail("not a granrheo checkpoint (no GRRHCKPT magic)");
  }
  if (bytes.size() < kCheckpointHeaderBytes + 8) {
    fail(fmt::format("truncated: {} bytes, shorter than the header", bytes.size()));
  }
  CheckpointImage image;
  image.header.version = read_at<std::uint32_t>(bytes, 8);
  if (image.header.version != kCheckpointFormatVersion) {
    fail(fmt::format("format version {}, this granrheo reads version {}", image.header.version,
                     kCheckpointFormatVersion));
  }
  image.header.dimension = read_at<std::uint32_t>(bytes, 12);
  image.header.config_hash = read_at<std::uint64_t>(bytes, 16);
  image.header.step = read_at<Step>(bytes, 24);
  const auto payload_bytes = read_at<std::uint64_t>(bytes, 32);
  const std::uint64_t expected = kCheckpointHeaderBytes + 8;
  if (payload_bytes > bytes.size() || payload_bytes + expected != bytes.size()) {
    fail(fmt::format("truncated or padded: {} bytes, the header announces {}", bytes.size(),
                     payload_bytes <= bytes.size()
                         ? fmt::format("{}", payload_bytes + expected)
                         : fmt::format("a payload of {}", payload_bytes)));
  }
  const std::string_view checked = std::string_view(bytes).substr(0, bytes.size() - 8);
  if (read_at<std::uint64_t>(bytes, bytes.size() - 8) != fnv1a(checked)) {
    fail("corrupted: the checksum does not match the contents");
  }
  if (image.header.dimension != 2 && image.header.dimension != 3) {
    fail(fmt::format("dimension {} is neither 2 nor 3", image.header.dimension));
  }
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
                     Particles<D>& particles, VerletList<D>& list) {
  if (image.header.dimension != static_cast<std::uint32_t>(D)) {
    throw CheckpointError(fmt::format("{}: written for a {}D run, read as {}D", image.name,
                                      image.header.dimension, D));
  }
  Reader reader(payload_of(image), image.name);
  visit_checkpoint<Reader, D>(reader, sample, particles, list);
  if (reader.left() != 0) {
    reader.fail(fmt::format("{} bytes after the last field: another layout", reader.left()));
  }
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
  return packing;
}

template <int D>
void restore_checkpoint(const CheckpointImage& image, protocol::Simulation<D>& simulation,
                        SampleCheckpoint& sample) {
  read_checkpoint<D>(image, sample, simulation.particles, simulation.list);
}

template std::string encode_checkpoint<2>(std::uint64_t, SampleCheckpoint&, Particles<2>&,
                                          VerletList<2>&);
template std::string encode_checkpoint<3>(std::uint64_t, SampleCheckpoint&, Particles<3>&,
                                          VerletList<3>&);
template void read_checkpoint<2>(const CheckpointImage&, SampleCheckpoint&, Particles<2>&,
                                 VerletList<2>&);
template void read_checkpoint<3>(const CheckpointImage&, SampleCheckpoint&, Particles<3>&,
                                 VerletList<3>&);
template protocol::Packing<2> checkpoint_packing<2>(const CheckpointImage&, SampleCheckpoint&);
template protocol::Packing<3> checkpoint_packing<3>(const CheckpointImage&, SampleCheckpoint&);
template void restore_checkpoint<2>(const CheckpointImage&, protocol::Simulation<2>&,
                                    SampleCheckpoint&);
template void restore_checkpoint<3>(const CheckpointImage&, protocol::Simulation<3>&,
                                    SampleCheckpoint&);

}  // namespace granrheo::io
