// The pair loop, written once for every contact law (HOOMD-style evaluator + loop).
//
// A step's force evaluations share their positions, so the work is split in two:
//   ContactSet::find   once per step: for each pair of the half list (see
//                      neighbor/verlet_list.hpp), r_ij = r_i - r_j - image shift; the pairs
//                      with |r_ij| < sigma_ij are kept with n_ij = r_ij / |r_ij|, the overlap
//                      sigma_ij - |r_ij| and the streaming term gamma_dot r_ij,x r_ij,y / |r_ij|.
//   ContactSet::apply  per evaluation (predictor and corrections): for each kept contact
//                      v_ij = (v_i - v_j) . n_ij + gamma_dot r_ij,x r_ij,y / |r_ij|
//                      i.e. [(v_i - v_j) + gamma_dot r_ij,y e_x] . n_ij with peculiar v: the
//                      streaming term turns them into the full relative velocity the dashpot
//                      needs (paper eq. 2), and across the Lees-Edwards boundary r_ij,y includes
//                      the image period, which supplies the image velocity shift gamma_dot L_y.
//                      The force (f_el + f_dis) n_ij (paper eqs. 1-2) is added to i and
//                      subtracted from j: momentum is conserved to round-off.
// The velocity-dependent pass touches only the contacts (about 57% of the list entries in the
// paper's 3D packing) and needs no square root or division.
//
// Threads run the tasks of one phase of the list at a time (VerletList::phases), so no two
// threads add to the same grain and every grain receives its terms in one fixed order: the
// forces are bit-identical for any thread count.
//
// With `Observe`, per-grain shares of the stress sums are recorded: each contact's full term
// goes to the lower index of its pair (the row that holds it), to be reduced in a fixed order
// by observe/stress.hpp.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "contact/normal_contact.hpp"
#include "core/particles.hpp"
#include "neighbor/verlet_list.hpp"

namespace granrheo {

// Per-grain shares of the contact sums of paper eq. (7), filled on output steps.
struct GrainObservables {
  std::vector<double> elastic_xy;       // sum over the grain's rows: r_ij,x f_el_ij,y
  std::vector<double> dissipative_xy;   // sum over the grain's rows: r_ij,x f_dis_ij,y
  std::vector<double> virial_trace;     // sum over the grain's rows: r_ij . f_ij (el + dis)
  std::vector<double> elastic_energy;   // sum over the grain's rows: U(overlap)
  std::vector<double> kinetic_xy;       // m v_x v_y (full-step peculiar velocity)
  std::vector<double> kinetic_trace;    // m |v|^2
  std::vector<std::uint32_t> contacts;  // number of overlapping neighbors (both sides)
  std::vector<double> overlap_ratio;    // largest overlap / smaller diameter of its rows

  void resize(std::size_t n) {
    for (auto* values : {&elastic_xy, &dissipative_xy, &virial_trace, &elastic_energy, &kinetic_xy,
                         &kinetic_trace, &overlap_ratio}) {
      values->assign(n, 0.0);
    }
    contacts.assign(n, 0);
  }
};

// Raw per-dimension arrays (std::type_identity keeps them out of template deduction).
template <int D>
using ConstArrays = std::type_identity_t<std::array<const double*, D>>;
template <int D>
using MutableArrays = std::type_identity_t<std::array<double*, D>>;

template <int D>
class ContactSet {
 public:
  // The overlapping pairs of `list` at the particles' current positions; `strain_rate` is that
  // of the step (the streaming term is stored with it).
  void find(const Particles<D>& particles, const VerletList<D>& list, double strain_rate) {
    const std::size_t n = particles.size();
    const std::size_t capacity = list.pair_entries();
    row_begin_.resize(n);
    row_end_.resize(n);
    if (partner_.size() < capacity) {
      partner_.resize(capacity);
      overlap_.resize(capacity);
      streaming_.resize(capacity);
      for (int d = 0; d < D; ++d) normal_[d].resize(capacity);
    }
    const auto& tasks = list.task_begin();
    const std::uint32_t* __restrict row = list.offsets().data();
    const std::uint32_t* __restrict neighbor = list.neighbors().data();
    const std::uint8_t* __restrict image = list.images().data();
    const auto& shifts = list.image_shifts();
    const double* __restrict radius = particles.radius.data();
    ConstArrays<D> position;
    for (int d = 0; d < D; ++d) position[d] = particles.position[d].data();
    std::uint32_t* __restrict partner = partner_.data();
    double* __restrict overlap = overlap_.data();
    double* __restrict streaming = streaming_.data();
    std::array<double*, D> normal;
    for (int d = 0; d < D; ++d) normal[d] = normal_[d].data();
    const auto task_count = static_cast<std::ptrdiff_t>(tasks.size()) - 1;

#pragma omp parallel for schedule(dynamic)
    for (std::ptrdiff_t task = 0; task < task_count; ++task) {
      // A task's contacts are packed from the slot of its first list entry: a row never has
      // more contacts than entries, so tasks cannot overlap.
      std::uint32_t slot = row[tasks[task]];
      for (std::uint32_t i = tasks[task]; i < tasks[task + 1]; ++i) {
        std::array<double, D> own_position;
        for (int d = 0; d < D; ++d) own_position[d] = position[d][i];
        const double own_radius = radius[i];
        row_begin_[i] = slot;
        // Branch-free compaction: every entry is written at `slot`, which advances only for a
        // contact (about half the entries are contacts, so a branch would be mispredicted).
        for (std::uint32_t entry = row[i]; entry < row[i + 1]; ++entry) {
          const std::uint32_t j = neighbor[entry];
          const std::uint8_t code = image[entry];
          std::array<double, D> r;
          double distance_squared = 0.0;
          for (int d = 0; d < D; ++d) {
            r[d] = own_position[d] - position[d][j] - shifts[d][code];
            distance_squared += r[d] * r[d];
          }
          const double contact_distance = own_radius + radius[j];
          const double distance = std::sqrt(distance_squared);
          const double inverse_distance = 1.0 / distance;
          partner[slot] = j;
          for (int d = 0; d < D; ++d) normal[d][slot] = r[d] * inverse_distance;
          overlap[slot] = contact_distance - distance;
          streaming[slot] = strain_rate * r[0] * r[1] * inverse_distance;
          slot +=
              static_cast<std::uint32_t>(distance_squared < contact_distance * contact_distance);
        }
        row_end_[i] = slot;
      }
    }
  }

  // Contact forces / m at the found contacts for the given (peculiar) velocities, written into
  // `acceleration` (overwritten, not added to).
  template <bool Observe, class Law>
  void apply(const Particles<D>& particles, ConstArrays<D> velocity, const VerletList<D>& list,
             const Law& law, MutableArrays<D> acceleration, GrainObservables* observables) const {
    const std::size_t n = particles.size();
    const auto& tasks = list.task_begin();
    const double inverse_mass = 1.0 / particles.mass;
    const std::uint32_t* __restrict partner = partner_.data();
    const double* __restrict overlap = overlap_.data();
    const double* __restrict streaming = streaming_.data();
    ConstArrays<D> normal;
    for (int d = 0; d < D; ++d) normal[d] = normal_[d].data();
    const double* radius = particles.radius.data();
    if constexpr (Observe) observables->resize(n);

#pragma omp parallel
    {
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        for (int d = 0; d < D; ++d) acceleration[d][i] = 0.0;
      }
      for (const std::vector<std::uint32_t>& phase : list.phases()) {
#pragma omp for schedule(dynamic)
        for (std::size_t k = 0; k < phase.size(); ++k) {
          const std::uint32_t task = phase[k];
          for (std::uint32_t i = tasks[task]; i < tasks[task + 1]; ++i) {
            std::array<double, D> own_velocity, force{};
            for (int d = 0; d < D; ++d) own_velocity[d] = velocity[d][i];
            double elastic_xy = 0.0, dissipative_xy = 0.0, virial = 0.0, energy = 0.0;
            double overlap_ratio = 0.0;
            for (std::uint32_t c = row_begin_[i]; c < row_end_[i]; ++c) {
              const std::uint32_t j = partner[c];
              double normal_velocity = streaming[c];
              for (int d = 0; d < D; ++d) {
                normal_velocity += (own_velocity[d] - velocity[d][j]) * normal[d][c];
              }
              const contact::NormalForce f = law.evaluate(overlap[c], normal_velocity);
              const double magnitude = (f.elastic + f.dissipative) * inverse_mass;
              for (int d = 0; d < D; ++d) {
                force[d] += magnitude * normal[d][c];
                acceleration[d][j] -= magnitude * normal[d][c];
              }
              if constexpr (Observe) {
                const double distance = radius[i] + radius[j] - overlap[c];
                // r_x f_y = |r| n_x n_y |f|: the shear component of the pair virial, eq. (7).
                const double shear_factor = distance * normal[0][c] * normal[1][c];
                elastic_xy += shear_factor * f.elastic;
                dissipative_xy += shear_factor * f.dissipative;
                virial += (f.elastic + f.dissipative) * distance;
                energy += law.energy(overlap[c]);
                overlap_ratio =
                    std::max(overlap_ratio, overlap[c] / (2.0 * std::min(radius[i], radius[j])));
                ++observables->contacts[j];
              }
            }
            for (int d = 0; d < D; ++d) acceleration[d][i] += force[d];
            if constexpr (Observe) {
              observables->elastic_xy[i] = elastic_xy;
              observables->dissipative_xy[i] = dissipative_xy;
              observables->virial_trace[i] = virial;
              observables->elastic_energy[i] = energy;
              observables->overlap_ratio[i] = overlap_ratio;
              observables->contacts[i] += row_end_[i] - row_begin_[i];
            }
          }
        }
      }
    }
  }

  // Number of contacts found.
  std::size_t size(const VerletList<D>& list) const {
    std::size_t total = 0;
    const auto& tasks = list.task_begin();
    for (std::size_t task = 0; task + 1 < tasks.size(); ++task) {
      for (std::uint32_t i = tasks[task]; i < tasks[task + 1]; ++i) {
        total += row_end_[i] - row_begin_[i];
      }
    }
    return total;
  }

  // Visits every contact (i, j) once, i < j, in row order.
  template <class Visitor>
  void for_each(std::size_t grains, Visitor&& visit) const {
    for (std::size_t i = 0; i < grains; ++i) {
      for (std::uint32_t c = row_begin_[i]; c < row_end_[i]; ++c) visit(i, partner_[c]);
    }
  }

 private:
  std::vector<std::uint32_t> row_begin_, row_end_;  // per grain: its contacts' slots
  std::vector<std::uint32_t> partner_;              // per slot: j
  std::array<std::vector<double>, D> normal_;       // per slot: n_ij
  std::vector<double> overlap_;                     // per slot: sigma_ij - |r_ij|
  std::vector<double> streaming_;                   // per slot: gamma_dot r_x r_y / |r_ij|
};

// Contact forces / m in one call (find, then apply), for callers that evaluate once per
// configuration (FIRE, tests). `contacts` is the caller's scratch.
template <bool Observe, int D, class Law>
void compute_contact_forces(const Particles<D>& particles, ConstArrays<D> velocity,
                            const VerletList<D>& list, double strain_rate, const Law& law,
                            MutableArrays<D> acceleration, GrainObservables* observables,
                            ContactSet<D>& contacts) {
  contacts.find(particles, list, strain_rate);
  contacts.template apply<Observe>(particles, velocity, list, law, acceleration, observables);
}

template <bool Observe, int D, class Law>
void compute_contact_forces(const Particles<D>& particles, ConstArrays<D> velocity,
                            const VerletList<D>& list, double strain_rate, const Law& law,
                            MutableArrays<D> acceleration, GrainObservables* observables) {
  ContactSet<D> contacts;
  compute_contact_forces<Observe>(particles, velocity, list, strain_rate, law, acceleration,
                                  observables, contacts);
}

}  // namespace granrheo
