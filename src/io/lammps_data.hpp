// A packing as a LAMMPS data file (read_data, atom_style sphere), so that LAMMPS can shear the
// very grains granrheo shears (bench/compare-lammps.sh). The file is
//
//   LAMMPS data file: <title>
//
//   N atoms
//   1 atom types
//
//   0 L_x xlo xhi
//   0 L_y ylo yhi
//   0 L_z zlo zhi                  (2D: -0.5 0.5 zlo zhi)
//   0 0 0 xy xz yz                 (triclinic, untilted: fix deform tilts it)
//
//   Atoms # sphere
//
//   id type diameter density x y z (N lines; id = Particles::id + 1, type 1)
//
//   Velocities
//
//   id vx vy vz wx wy wz           (N lines, the peculiar velocities; no spin)
//
// Positions are wrapped into the box [0, L); in 2D z = 0. Every number is written with 17
// significant digits, so reading the file back gives the same doubles.
//
// Mass: granrheo gives every grain the mass Particles::mass. LAMMPS's atom_style sphere sets a
// grain's mass to density * (4/3) pi r^3, in 2D as in 3D (atom_vec_sphere.cpp, LAMMPS 2021-2022),
// so the density column is mass / ((4/3) pi r^3).
#pragma once

#include <string>

#include "core/box.hpp"
#include "core/particles.hpp"

namespace granrheo::io {

// The per-atom density for which LAMMPS's atom_style sphere gives a grain of this diameter the
// mass `mass`.
double lammps_sphere_density(double diameter, double mass);

// The whole data file; `title` becomes the first line after "LAMMPS data file: ".
template <int D>
std::string format_lammps_data(const Particles<D>& particles, const Box<D>& box,
                               const std::string& title);

// Writes format_lammps_data to `path`; throws std::runtime_error naming the path on failure.
template <int D>
void write_lammps_data(const std::string& path, const Particles<D>& particles, const Box<D>& box,
                       const std::string& title);

}  // namespace granrheo::io
