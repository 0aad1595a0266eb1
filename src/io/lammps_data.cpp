#include "io/lammps_data.hpp"

#include <fmt/format.h>

#include <fstream>
#include <iterator>
#include <numbers>
#include <stdexcept>

#include "space/lees_edwards.hpp"

namespace granrheo::io {

double lammps_sphere_density(double diameter, double mass) {
  const double radius = 0.5 * diameter;
  return mass / (4.0 / 3.0 * std::numbers::pi * radius * radius * radius);
}

template <int D>
std::string format_lammps_data(const Particles<D>& particles, const Box<D>& box,
                               const std::string& title) {
  // A wrapped copy: the packing itself stays as it is.
  Particles<D> wrapped;
  for (int d = 0; d < D; ++d) wrapped.position[d] = particles.position[d];
  wrapped.radius = particles.radius;
  LeesEdwards<D>::periodic(box).wrap(wrapped);

  const std::size_t n = particles.size();
  std::string text;
  auto out = std::back_inserter(text);
  fmt::format_to(out, "LAMMPS data file: {}\n\n{} atoms\n1 atom types\n\n", title, n);
  constexpr const char* kAxis[3] = {"x", "y", "z"};
  for (int d = 0; d < 3; ++d) {
    if (d < D) {
      fmt::format_to(out, "0 {:.17g} {}lo {}hi\n", box.length[d], kAxis[d], kAxis[d]);
    } else {
      fmt::format_to(out, "-0.5 0.5 zlo zhi\n");
    }
  }
  fmt::format_to(out, "0 0 0 xy xz yz\n\nAtoms # sphere\n\n");
  for (std::size_t i = 0; i < n; ++i) {
    const double diameter = 2.0 * particles.radius[i];
    fmt::format_to(out, "{} 1 {:.17g} {:.17g}", particles.id[i] + 1, diameter,
                   lammps_sphere_density(diameter, particles.mass));
    for (int d = 0; d < 3; ++d)
      fmt::format_to(out, " {:.17g}", d < D ? wrapped.position[d][i] : 0.0);
    fmt::format_to(out, "\n");
  }
  fmt::format_to(out, "\nVelocities\n\n");
  for (std::size_t i = 0; i < n; ++i) {
    fmt::format_to(out, "{}", particles.id[i] + 1);
    for (int d = 0; d < 3; ++d) {
      fmt::format_to(out, " {:.17g}", d < D ? particles.velocity[d][i] : 0.0);
    }
    fmt::format_to(out, " 0 0 0\n");
  }
  return text;
}

template <int D>
void write_lammps_data(const std::string& path, const Particles<D>& particles, const Box<D>& box,
                       const std::string& title) {
  std::ofstream file(path);
  file << format_lammps_data(particles, box, title);
  file.close();
  if (!file) throw std::runtime_error(fmt::format("cannot write the LAMMPS data file '{}'", path));
}

template std::string format_lammps_data<2>(const Particles<2>&, const Box<2>&, const std::string&);
template std::string format_lammps_data<3>(const Particles<3>&, const Box<3>&, const std::string&);
template void write_lammps_data<2>(const std::string&, const Particles<2>&, const Box<2>&,
                                   const std::string&);
template void write_lammps_data<3>(const std::string&, const Particles<3>&, const Box<3>&,
                                   const std::string&);

}  // namespace granrheo::io
