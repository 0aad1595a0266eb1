// The LAMMPS data file writer (io/lammps_data): header counts, box, the Atoms and Velocities
// sections read back to the same numbers, positions wrapped into the box, and the density that
// makes LAMMPS's sphere mass (density * (4/3) pi r^3) the grains' mass.
#include "io/lammps_data.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "protocol/preparation.hpp"

namespace granrheo::io {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The lines of one section ("Atoms # sphere", "Velocities"): after its header and the blank
// line, up to the next blank line.
std::vector<std::string> section(const std::vector<std::string>& lines, const std::string& name) {
  std::size_t at = 0;
  while (at < lines.size() && lines[at] != name) ++at;
  std::vector<std::string> body;
  for (std::size_t k = at + 2; k < lines.size() && !lines[k].empty(); ++k) body.push_back(lines[k]);
  return body;
}

struct AtomLine {
  std::int64_t id = 0;
  int type = 0;
  double diameter = 0.0, density = 0.0;
  double x = 0.0, y = 0.0, z = 0.0;
};

AtomLine parse_atom(const std::string& line) {
  AtomLine atom;
  std::istringstream in(line);
  in >> atom.id >> atom.type >> atom.diameter >> atom.density >> atom.x >> atom.y >> atom.z;
  EXPECT_TRUE(in) << line;
  std::string rest;
  EXPECT_FALSE(in >> rest) << "extra column in: " << line;
  return atom;
}

double lammps_mass(const AtomLine& atom) {
  const double r = 0.5 * atom.diameter;
  return atom.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

// Three disks, reordered (ids not in index order), one outside the box on each side.
Particles<2> three_disks() {
  Particles<2> disks;
  disks.resize(3);
  disks.position[0] = {1.25, -0.5, 10.75};
  disks.position[1] = {2.0, 7.5, 8.5};
  disks.velocity[0] = {0.125, -0.25, 0.0};
  disks.velocity[1] = {0.5, 0.0, -1.0 / 3.0};
  disks.radius = {0.35, 0.5, 0.45};
  disks.id = {2, 0, 1};
  return disks;
}

Box<2> rectangle() {
  Box<2> box;
  box.length = {10.0, 8.0};
  return box;
}

TEST(LammpsData, HeaderCountsAndTriclinicBox2D) {
  const std::vector<std::string> lines =
      lines_of(format_lammps_data<2>(three_disks(), rectangle(), "three disks"));
  ASSERT_GE(lines.size(), 12u);
  EXPECT_EQ(lines[0], "LAMMPS data file: three disks");
  EXPECT_EQ(lines[2], "3 atoms");
  EXPECT_EQ(lines[3], "1 atom types");
  EXPECT_EQ(lines[5], "0 10 xlo xhi");
  EXPECT_EQ(lines[6], "0 8 ylo yhi");
  EXPECT_EQ(lines[7], "-0.5 0.5 zlo zhi");  // 2D: a unit slab around z = 0
  EXPECT_EQ(lines[8], "0 0 0 xy xz yz");
  EXPECT_EQ(section(lines, "Atoms # sphere").size(), 3u);
  EXPECT_EQ(section(lines, "Velocities").size(), 3u);
}

TEST(LammpsData, AtomsReadBackWrappedWithIdsDiametersAndUnitMass) {
  const Particles<2> disks = three_disks();
  const std::vector<std::string> atoms =
      section(lines_of(format_lammps_data<2>(disks, rectangle(), "t")), "Atoms # sphere");
  ASSERT_EQ(atoms.size(), 3u);
  const std::vector<std::array<double, 2>> wrapped = {{1.25, 2.0}, {9.5, 7.5}, {0.75, 0.5}};
  for (std::size_t i = 0; i < 3; ++i) {
    const AtomLine atom = parse_atom(atoms[i]);
    EXPECT_EQ(atom.id, disks.id[i] + 1);  // LAMMPS ids start at 1
    EXPECT_EQ(atom.type, 1);
    EXPECT_EQ(atom.diameter, 2.0 * disks.radius[i]);  // 17 digits: the same double
    EXPECT_NEAR(lammps_mass(atom), disks.mass, 1e-14);
    EXPECT_DOUBLE_EQ(atom.x, wrapped[i][0]) << i;
    EXPECT_DOUBLE_EQ(atom.y, wrapped[i][1]) << i;
    EXPECT_EQ(atom.z, 0.0);
  }
}

TEST(LammpsData, VelocitiesReadBackWithoutSpin) {
  const Particles<2> disks = three_disks();
  const std::vector<std::string> velocities =
      section(lines_of(format_lammps_data<2>(disks, rectangle(), "t")), "Velocities");
  ASSERT_EQ(velocities.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    std::istringstream in(velocities[i]);
    std::int64_t id = 0;
    double vx, vy, vz, wx, wy, wz;
    ASSERT_TRUE(in >> id >> vx >> vy >> vz >> wx >> wy >> wz) << velocities[i];
    EXPECT_EQ(id, disks.id[i] + 1);
    EXPECT_EQ(vx, disks.velocity[0][i]);  // -1/3 survives the round trip bit for bit
    EXPECT_EQ(vy, disks.velocity[1][i]);
    EXPECT_EQ(vz, 0.0);
    EXPECT_EQ(wx, 0.0);
    EXPECT_EQ(wy, 0.0);
    EXPECT_EQ(wz, 0.0);
  }
}

TEST(LammpsData, DensityGivesTheMassForAnyDiameterAndMass) {
  for (double diameter : {0.7, 0.8, 0.9, 1.0}) {
    for (double mass : {1.0, 2.5}) {
      AtomLine atom;
      atom.diameter = diameter;
      atom.density = lammps_sphere_density(diameter, mass);
      EXPECT_NEAR(lammps_mass(atom), mass, 1e-14 * mass);
    }
  }
  // The unit sphere: density 6 / pi.
  EXPECT_NEAR(lammps_sphere_density(1.0, 1.0), 6.0 / std::numbers::pi, 1e-15);
}

TEST(LammpsData, RandomSpherePackingKeepsEveryGrainInsideTheCubicBox) {
  protocol::PackingSpec spec;
  spec.diameters = {0.7, 0.8, 0.9, 1.0};
  spec.counts = {25, 25, 25, 25};
  spec.phi = 0.6;
  protocol::Packing<3> packing = protocol::random_packing<3>(spec);
  // Grains outside the box, as between neighbor builds of a run: whole periods away.
  const double x0 = packing.particles.position[0][0];
  const double z1 = packing.particles.position[2][1];
  packing.particles.position[0][0] -= packing.box.length[0];
  packing.particles.position[2][1] += 2.0 * packing.box.length[2];
  const std::vector<std::string> lines =
      lines_of(format_lammps_data<3>(packing.particles, packing.box, "spheres"));
  EXPECT_EQ(lines[2], "100 atoms");
  const double side = packing.box.length[0];
  std::istringstream x_line(lines[5]);
  double lo = -1.0, hi = 0.0;
  x_line >> lo >> hi;
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, side);
  const std::vector<std::string> atoms = section(lines, "Atoms # sphere");
  ASSERT_EQ(atoms.size(), 100u);
  std::map<double, int> per_diameter;
  for (std::size_t i = 0; i < atoms.size(); ++i) {
    const AtomLine atom = parse_atom(atoms[i]);
    for (double coordinate : {atom.x, atom.y, atom.z}) {
      EXPECT_GE(coordinate, 0.0) << atoms[i];
      EXPECT_LT(coordinate, side) << atoms[i];
    }
    EXPECT_NEAR(lammps_mass(atom), 1.0, 1e-14);
    ++per_diameter[atom.diameter];
  }
  EXPECT_EQ(per_diameter.size(), 4u);
  for (const auto& [diameter, count] : per_diameter) EXPECT_EQ(count, 25) << diameter;
  // The wrapped grains, at their periodic images.
  EXPECT_NEAR(parse_atom(atoms[0]).x, x0, 1e-12);
  EXPECT_NEAR(parse_atom(atoms[1]).z, z1, 1e-12);
}

TEST(LammpsData, WritesTheFileAndNamesAnUnwritablePath) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "granrheo_lammps_data_test.data";
  write_lammps_data<2>(path.string(), three_disks(), rectangle(), "file");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), format_lammps_data<2>(three_disks(), rectangle(), "file"));
  std::filesystem::remove(path);
  const std::string bad =
      (std::filesystem::temp_directory_path() / "no-such-dir" / "x.data").string();
  try {
    write_lammps_data<2>(bad, three_disks(), rectangle(), "file");
    FAIL() << "no error for " << bad;
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(bad), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace granrheo::io
