// Prepared packing files (io/packing_file): the binary file reads back to the same bits; a
// truncated, corrupted, other-version or other-dimension file, and one that does not fit the
// config, is refused with one line naming system.packing and the file; a LAMMPS data file that
// granrheo wrote reads back to the same grains, and one written elsewhere (comments, sections in
// any order, a box not at 0, image flags, no velocities) is read as LAMMPS reads it.
#include "io/packing_file.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>

#include "contact/laws.hpp"
#include "io/lammps_data.hpp"
#include "io/tagged_file.hpp"

namespace granrheo::io {
namespace {

protocol::PackingSpec small_spec() {
  protocol::PackingSpec spec;
  spec.diameters = {0.8, 1.0};
  spec.counts = {20, 30};
  spec.phi = 0.6;
  spec.seed = 7;
  spec.k = 2.0;
  spec.skin = 0.25;
  spec.fire.force_tolerance = 1e-9;
  spec.fire.max_iterations = 1234;
  return spec;
}

// A packing whose every array holds values of their own (not FIRE's, which is not under test).
template <int D>
protocol::Packing<D> small_packing(const protocol::PackingSpec& spec) {
  protocol::Packing<D> packing = protocol::random_packing<D>(spec);
  Particles<D>& p = packing.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int d = 0; d < D; ++d) {
      p.velocity[d][i] = 1e-3 * static_cast<double>(i) / 3.0 - 0.01 * d;
      p.acceleration[d][i] = -1e-5 * static_cast<double>(i * i) / 7.0;
    }
    p.id[i] = static_cast<std::uint32_t>((i * 17) % p.size());  // a permutation of 0 ... 49
  }
  packing.relaxation = {4321, 3.25e-11, true, false};
  return packing;
}

Config config_of(const protocol::PackingSpec& spec, int dimension) {
  Config config;
  config.system.dimension = dimension;
  config.system.n = 50;
  config.system.phi = spec.phi;
  config.system.species = {{0.8, 20}, {1.0, 30}};
  return config;
}

template <int D>
void expect_same_grains(const Particles<D>& a, const Particles<D>& b) {
  for (int d = 0; d < D; ++d) {
    EXPECT_EQ(a.position[d], b.position[d]);
    EXPECT_EQ(a.velocity[d], b.velocity[d]);
  }
  EXPECT_EQ(a.radius, b.radius);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.mass, b.mass);
}

// The message of the PackingError that parsing `bytes` throws ("" if none).
template <int D>
std::string refusal(const std::string& bytes, const std::string& name = "p.bin") {
  try {
    parse_packing<D>(bytes, name);
  } catch (const PackingError& error) {
    return error.what();
  }
  return "";
}

void expect_refused(const std::string& message, const std::string& what) {
  EXPECT_EQ(message.rfind("system.packing: p.bin: ", 0), 0u) << message;
  EXPECT_NE(message.find(what), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(PackingFile, RoundTripsEveryBit) {
  const protocol::PackingSpec spec = small_spec();
  const protocol::Packing<3> packing = small_packing<3>(spec);
  const LoadedPacking<3> loaded = parse_packing<3>(encode_packing<3>(packing, spec), "p.bin");
  expect_same_grains(packing.particles, loaded.packing.particles);
  for (int d = 0; d < 3; ++d) {
    EXPECT_EQ(packing.particles.acceleration[d], loaded.packing.particles.acceleration[d]);
  }
  EXPECT_EQ(packing.box.length, loaded.packing.box.length);
  EXPECT_EQ(loaded.packing.relaxation.iterations, 4321);
  EXPECT_EQ(loaded.packing.relaxation.max_force, 3.25e-11);
  EXPECT_TRUE(loaded.packing.relaxation.converged);
  EXPECT_TRUE(loaded.packing.has_relaxation);
  ASSERT_TRUE(loaded.spec);
  EXPECT_EQ(loaded.spec->diameters, spec.diameters);
  EXPECT_EQ(loaded.spec->counts, spec.counts);
  EXPECT_EQ(loaded.spec->phi, spec.phi);
  EXPECT_EQ(loaded.spec->seed, spec.seed);
  EXPECT_EQ(loaded.spec->k, spec.k);
  EXPECT_EQ(loaded.spec->skin, spec.skin);
  EXPECT_EQ(loaded.spec->fire.force_tolerance, spec.fire.force_tolerance);
  EXPECT_EQ(loaded.spec->fire.max_iterations, spec.fire.max_iterations);
  EXPECT_NO_THROW(check_packing_config(loaded, config_of(spec, 3)));
}

// The law is a field after the grains, written for any law but the default "linear": a file of
// the linear law has the layout it always had (so files written before the law existed read as
// linear), and another law's file reads back with its law.
TEST(PackingFile, KeepsTheContactLaw) {
  protocol::PackingSpec spec = small_spec();
  const protocol::Packing<3> packing = small_packing<3>(spec);
  const std::string linear = encode_packing<3>(packing, spec);
  EXPECT_EQ(parse_packing<3>(linear, "p.bin").spec->law, "linear");
  spec.law = "hertz";
  const std::string hertz = encode_packing<3>(packing, spec);
  EXPECT_EQ(hertz.size(), linear.size() + 4 + 8);  // one tag and one 8-byte value more
  const LoadedPacking<3> loaded = parse_packing<3>(hertz, "p.bin");
  EXPECT_EQ(loaded.spec->law, "hertz");
  Config config = config_of(spec, 3);
  config.contact.law = "hertz";
  EXPECT_NO_THROW(check_packing_config(loaded, config));
  // The file holds the law's position in kContactLawNames: positions never change.
  EXPECT_STREQ(contact::kContactLawNames[1], "hertz");
  EXPECT_STREQ(contact::kContactLawNames[2], "linear-friction");
  EXPECT_STREQ(contact::kContactLawNames[3], "hertz-mindlin");
  // A law this granrheo does not know (a later one's file: the first position after the list)
  // is refused.
  spec.law = "a-later-law";
  expect_refused(refusal<3>(encode_packing<3>(packing, spec)),
                 "contact law number " + std::to_string(std::size(contact::kContactLawNames)) +
                     " is not one this granrheo knows");
}

TEST(PackingFile, WritesAtomicallyAndReadsBack) {
  const protocol::PackingSpec spec = small_spec();
  const protocol::Packing<2> packing = small_packing<2>(spec);
  const auto path = std::filesystem::temp_directory_path() / "granrheo_packing_file_test_2d.bin";
  write_packing_file<2>(path.string(), packing, spec);
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  const LoadedPacking<2> loaded = read_packing<2>(path.string());
  expect_same_grains(packing.particles, loaded.packing.particles);
  EXPECT_EQ(loaded.path, path.string());
  std::filesystem::remove(path);
  try {
    read_packing<2>(path.string());
    ADD_FAILURE() << "a missing file was read";
  } catch (const PackingError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind("system.packing: ", 0), 0u) << message;
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  }
}

TEST(PackingFile, RefusesTruncatedCorruptedAndOtherVersions) {
  const protocol::PackingSpec spec = small_spec();
  const std::string bytes = encode_packing<3>(small_packing<3>(spec), spec);
  for (const std::size_t length : {std::size_t{0}, std::size_t{5}, std::size_t{20},
                                   std::size_t{100}, bytes.size() / 2, bytes.size() - 1}) {
    const std::string message = refusal<3>(bytes.substr(0, length));
    EXPECT_FALSE(message.empty()) << length;
    EXPECT_EQ(message.rfind("system.packing: p.bin: ", 0), 0u) << message;
  }
  expect_refused(refusal<3>(bytes.substr(0, 100)), "truncated");

  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  expect_refused(refusal<3>(flipped), "checksum");

  // Another version with a valid checksum: refused by its version, not by the checksum.
  std::string other = bytes.substr(0, bytes.size() - 8);
  const std::uint32_t version = kPackingFormatVersion + 1;
  std::memcpy(other.data() + 8, &version, sizeof(version));
  const std::uint64_t checksum = fnv1a(other);
  other.append(reinterpret_cast<const char*>(&checksum), sizeof(checksum));
  expect_refused(refusal<3>(other), fmt::format("format version {}", version));

  expect_refused(refusal<2>(bytes), "a 3D packing, system.dimension = 2");
  expect_refused(refusal<3>("GRRHCKPT and the rest of a checkpoint"), "neither");
  expect_refused(refusal<3>(""), "neither");
}

template <class Mutate>
std::string mismatch(Mutate mutate) {
  const protocol::PackingSpec spec = small_spec();
  const LoadedPacking<3> loaded =
      parse_packing<3>(encode_packing<3>(small_packing<3>(spec), spec), "p.bin");
  Config config = config_of(spec, 3);
  mutate(config);
  try {
    check_packing_config(loaded, config);
  } catch (const PackingError& error) {
    return error.what();
  }
  return "";
}

TEST(PackingFile, RefusesAConfigItDoesNotFit) {
  expect_refused(mismatch([](Config& c) {
                   c.system.n = 60;
                   c.system.species = {{0.8, 30}, {1.0, 30}};
                 }),
                 "the file holds 50 grains, system.n = 60");
  expect_refused(mismatch([](Config& c) {
                   c.system.species = {{0.7, 20}, {1.0, 30}};
                 }),
                 "the file's grains are [20 x 0.8, 30 x 1] (count x diameter), the config's "
                 "species [20 x 0.7, 30 x 1]");
  expect_refused(mismatch([](Config& c) { c.system.species = {{0.8, 25}, {1.0, 25}}; }), "species");
  expect_refused(mismatch([](Config& c) { c.system.phi = 0.6 * (1 + 1e-10); }),
                 "the file's packing fraction is 0.59999999999999998, system.phi = 0.6");
  // A packing of the linear law is another packing than a Hertzian one (FIRE minimised another
  // energy).
  expect_refused(mismatch([](Config& c) { c.contact.law = "hertz"; }),
                 "prepared with contact.law = \"linear\", the config's is \"hertz\"");
  // The seed does not matter, nor the order the species are listed in.
  EXPECT_EQ(mismatch([](Config& c) {
              c.system.seed = 99;
              c.system.species = {{1.0, 30}, {0.8, 20}};
            }),
            "");
}

TEST(PackingFile, ReadsBackTheLammpsDataFileItWrites) {
  const protocol::PackingSpec spec = small_spec();
  for (const int dimension : {2, 3}) {
    auto check = [&]<int D>() {
      const protocol::Packing<D> packing = small_packing<D>(spec);
      const std::string text = format_lammps_data<D>(packing.particles, packing.box, "test");
      const LoadedPacking<D> loaded = parse_packing<D>(text, "p.bin");
      expect_same_grains(packing.particles, loaded.packing.particles);  // positions lie in the box
      EXPECT_EQ(packing.box.length, loaded.packing.box.length);
      EXPECT_FALSE(loaded.packing.has_relaxation);
      EXPECT_FALSE(loaded.spec);
      EXPECT_NO_THROW(check_packing_config(loaded, config_of(spec, D)));
    };
    if (dimension == 2) {
      check.template operator()<2>();
    } else {
      check.template operator()<3>();
    }
  }
}

// Written elsewhere: title, comments, blank lines, Velocities before Atoms, a box from -1,
// image flags, a section granrheo does not need.
constexpr const char* kForeign = R"(LAMMPS data file via write_data, version 2 Aug 2023

# a comment line
3 atoms   # three of them
1 atom types
-1.0 3.0 xlo xhi
-2 2 ylo yhi

0.5 4.5 zlo zhi
0.0 0.0 0.0 xy xz yz

Velocities

30 0.5 0 0 0 0 0
10 1e-3 -2e-3 3e-3 0 0 0
20 0 0 -1 0 0 0

Masses

1 0.5235987755982988

Atoms # sphere

20 1 1.0 1.9098593171027443 2.5 -2.0 4.5 0 0 0
10 1 1.0 1.9098593171027443 -1.0 1.5 0.5 -1 0 0
30 1 1.0 1.9098593171027443 3.5 0.0 1.0 0 0 2
)";

TEST(PackingFile, ReadsALammpsDataFileWrittenElsewhere) {
  const LoadedPacking<3> loaded = parse_packing<3>(kForeign, "p.bin");
  const Particles<3>& p = loaded.packing.particles;
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(loaded.packing.box.length, (Vec<3>{4.0, 4.0, 4.0}));
  // File order is kept; ids by rank (10, 20, 30 -> 0, 1, 2); shifted to 0 and wrapped.
  EXPECT_EQ(p.id, (std::vector<std::uint32_t>{1, 0, 2}));
  EXPECT_EQ(p.position[0], (std::vector<double>{3.5, 0.0, 0.5}));
  EXPECT_EQ(p.position[1], (std::vector<double>{0.0, 3.5, 2.0}));
  EXPECT_EQ(p.position[2], (std::vector<double>{0.0, 0.0, 0.5}));
  EXPECT_EQ(p.velocity[0], (std::vector<double>{0.0, 1e-3, 0.5}));
  EXPECT_EQ(p.velocity[2], (std::vector<double>{-1.0, 3e-3, 0.0}));
  EXPECT_EQ(p.radius, (std::vector<double>{0.5, 0.5, 0.5}));

  // Without the Velocities section the grains are at rest.
  std::string still = kForeign;
  still.erase(still.find("Velocities"), still.find("Masses") - still.find("Velocities"));
  const LoadedPacking<3> at_rest = parse_packing<3>(still, "p.bin");
  EXPECT_EQ(at_rest.packing.particles.velocity[0], (std::vector<double>{0.0, 0.0, 0.0}));
}

std::string with(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(PackingFile, RefusesLammpsDataFilesItCannotShear) {
  const std::string text = kForeign;
  expect_refused(refusal<3>(with(text, "0.0 0.0 0.0 xy", "0.5 0.0 0.0 xy")), "tilted");
  expect_refused(refusal<3>(with(text, "20 1 1.0 1.9098593171027443", "20 1 1.0 2.5")),
                 "share one mass");
  expect_refused(refusal<3>(with(text, "Atoms # sphere", "Atoms # atomic")), "atom_style sphere");
  expect_refused(refusal<3>(with(text, "3 atoms", "4 atoms")), "holds 3 atoms");
  expect_refused(refusal<3>(with(text, "30 1 1.0", "10 1 1.0")), "appears twice");
  expect_refused(refusal<3>(with(text, " 3.5 0.0 1.0 0 0 2", " 3.5 0.0 1.0 0 0")), "columns");
  expect_refused(refusal<3>(with(text, "-2 2 ylo yhi", "")), "ylo yhi");
  expect_refused(refusal<3>(with(text, "2.5 -2.0 4.5", "2.5 -2.0 nan")), "not a finite number");
  expect_refused(refusal<2>(text), "off the plane");
}

}  // namespace
}  // namespace granrheo::io
