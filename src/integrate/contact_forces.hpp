// The pair loop, written once for every contact law (HOOMD-style evaluator + loop).
//
// A step's force evaluations share their positions, so the work is split in two:
//   ContactSet::find_task  the step's first evaluation (find_and_apply, find_and_add_in_team):
//              for each pair of the half list (see neighbor/verlet_list.hpp),
//              r_ij = r_i - r_j - image shift; the pairs with
//              |r_ij| < sigma_ij are kept with n_ij = r_ij / |r_ij|, the overlap
//              sigma_ij - |r_ij|, and their forces are added as in add_in_team.
//   ContactSet::add_in_team  each further evaluation (the corrections), over the kept contacts:
//              v_ij = (v_i - v_j) . n_ij + gamma_dot r_ij,x r_ij,y / |r_ij|
//              i.e. [(v_i - v_j) + gamma_dot r_ij,y e_x] . n_ij with peculiar v: the streaming
//              term turns them into the full relative velocity the dashpot needs (paper eq. 2),
//              and across the Lees-Edwards boundary r_ij,y includes the image period, which
//              supplies the image velocity shift gamma_dot L_y. The force (f_el + f_dis) n_ij
//              (paper eqs. 1-2) is added to i and subtracted from j: momentum is conserved to
//              round-off.
// The velocity-dependent pass touches only the contacts (about 57% of the list entries in the
// paper's 3D packing) and needs no square root or division. Both passes add the forces with one
// row loop (add_row_forces).
//
// find_task works a task in three loops: the separations and the contact test of every
// entry, each written to the next free contact slot without a branch; the square roots and
// divisions of the task's contacts in one vectorised loop over contiguous slots (vectorised,
// a square root and division cost a fraction of the scalar pair: docs/performance.md); the
// forces, row by row. The arithmetic is that of one loop per entry, so the bits are the same.
//
// Threads run the tasks of one phase of the list at a time (VerletList::phases), so no two
// threads add to the same grain and every grain receives its terms in one fixed order: the
// forces are bit-identical for any thread count. find_and_apply opens its own parallel region
// (FIRE, the analysis, tests); the integrator runs a whole step in one region and calls the
// `_in_team` variants from every thread of it.
//
// With `Observe`, each task's sums of the stress terms are recorded (StepObservables): each
// contact's whole term, once, in the order of the task's rows, to be added up in task order by
// observe/stress.hpp.
#pragma once

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <vector>

#include "contact/frictional_contact.hpp"
#include "contact/normal_contact.hpp"
#include "core/particles.hpp"
#include "core/threads.hpp"
#include "integrate/friction.hpp"
#include "neighbor/pair_history.hpp"
#include "neighbor/verlet_list.hpp"

namespace granrheo {

// Sums of the contact terms of paper eq. (7) over a group of pairs, each pair once.
struct ContactSums {
  double elastic_xy = 0.0;         // sum r_ij,x f_el_ij,y
  double dissipative_xy = 0.0;     // sum r_ij,x f_dis_ij,y
  double virial_trace = 0.0;       // sum r_ij . f_ij (el + dis)
  double elastic_energy = 0.0;     // sum U(overlap)
  double dissipation = 0.0;        // sum -f_dis v_ij: the power the dashpots take out (>= 0)
  double max_overlap_ratio = 0.0;  // largest overlap / smaller diameter of its pair
  std::uint64_t contacts = 0;      // pairs in contact
  std::uint64_t sliding = 0;       // of them, at the Coulomb limit (frictional laws)

  void add(const ContactSums& other) {
    elastic_xy += other.elastic_xy;
    dissipative_xy += other.dissipative_xy;
    virial_trace += other.virial_trace;
    elastic_energy += other.elastic_energy;
    dissipation += other.dissipation;
    max_overlap_ratio = std::max(max_overlap_ratio, other.max_overlap_ratio);
    contacts += other.contacts;
    sliding += other.sliding;
  }
};

// Sums of the kinetic terms over a block of grains, at the full-step peculiar velocity.
struct KineticSums {
  double xy = 0.0;          // sum m v_x v_y
  double trace = 0.0;       // sum m |v|^2
  double rotational = 0.0;  // sum I |w|^2 (frictional laws; zero otherwise)

  void add(const KineticSums& other) {
    xy += other.xy;
    trace += other.trace;
    rotational += other.rotational;
  }
};

// What an output step records, in parts whose boundaries do not depend on the thread count: the
// contact sums of each task of the neighbor list (its rows in order, filled by ContactSet) and
// the kinetic sums of fixed blocks of grains (filled by the integrator). observe/stress.hpp adds
// the parts in order, so the result has the same bits for any thread count. A few parts per
// task or block instead of shares per grain: the stress sums need no per-grain arrays.
struct StepObservables {
  std::vector<ContactSums> contact_parts;
  std::vector<KineticSums> kinetic_parts;
};

// Raw per-dimension arrays (std::type_identity keeps them out of template deduction).
template <int D>
using ConstArrays = std::type_identity_t<std::array<const double*, D>>;
template <int D>
using MutableArrays = std::type_identity_t<std::array<double*, D>>;

// What a frictional law's pass needs besides the frictionless pass's arguments
// (integrate/friction.hpp has the kinematics). Per grain: the spins fed to the tangential
// dashpot (the predicted full-step spins, as the velocities are), the half-step spins of the
// stretch's drift (read by the first evaluation of a step), and the torque sums, to which a
// pass adds tau / (c m) (Particles::kInertiaFactor), so that the caller's angular acceleration
// is the sum over R^2. Per pair: the history, whose values are the stretch xi (components 0 ..
// D-1) and the separation r_ij of the last step in contact (D .. 2D-1).
template <int D>
struct FrictionPass {
  static constexpr int S = Particles<D>::kSpinComponents;
  std::array<const double*, S> spin{};
  std::array<const double*, S> half_step_spin{};
  std::array<double*, S> torque{};
  // Per grain, filled by the first evaluation of a step: sum over its contacts of w max(eta,
  // eta_t) and of w eta_t a^2, the damping that bounds its diagonal (the integrator's relaxed
  // corrections, sllod_leapfrog.hpp).
  double* translational_damping = nullptr;
  double* rotational_damping = nullptr;
  PairHistory<D, 2 * D>* history = nullptr;
  double dt = 0.0;
  // The step's last evaluation: its force is the step's, and the stretch a slide leaves is kept.
  bool commit = false;
};

template <int D>
class ContactSet {
 public:
  // The first force evaluation at new positions: finds the overlapping pairs of `list` (and
  // keeps them for `add_in_team`) and adds their forces. `strain_rate` is that of the step.
  // Writes the contact forces / m into `acceleration` (overwritten, not added to). With
  // `Observe`, the contact parts of `observables` are written; its kinetic parts are left as
  // they are (the integrator fills them).
  template <bool Observe, class Law>
  void find_and_apply(const Particles<D>& particles, ConstArrays<D> velocity,
                      const VerletList<D>& list, double strain_rate, const Law& law,
                      MutableArrays<D> acceleration, StepObservables* observables) {
    find_and_apply_impl<Observe, false>(particles, velocity, list, strain_rate, law, acceleration,
                                        observables);
  }

  // The same for grains at rest in a box at rest (FIRE): every normal velocity is zero, so the
  // velocities are not read; the forces have the same bits as find_and_apply's with zero
  // velocities and strain rate (a dashpot's force at zero velocity is a zero added to a
  // positive elastic force).
  template <class Law>
  void find_and_apply_at_rest(const Particles<D>& particles, const VerletList<D>& list,
                              const Law& law, MutableArrays<D> acceleration) {
    find_and_apply_impl<false, true>(particles, ConstArrays<D>{}, list, 0.0, law, acceleration,
                                     nullptr);
  }

  // The two evaluations for a caller that runs the whole step in one parallel region
  // (SllodLeapfrog), the first and each further one: every thread of the team calls them, or
  // one thread outside any region. They open no region of their own and add to `acceleration`,
  // which the caller has zeroed (the observables' contact parts are overwritten); the tasks run
  // phase by phase as above, with a barrier after each phase. Call prepare() first, outside the
  // region.
  // `frictional`: slots for a frictional law's pass too (each contact's list entry and stretch).
  void prepare(std::size_t grains, const VerletList<D>& list, StepObservables* observables,
               bool frictional = false) {
    reserve(grains, list.pair_entries(), frictional);
    const std::size_t tasks = list.task_begin().empty() ? 0 : list.task_begin().size() - 1;
    if (observables != nullptr) observables->contact_parts.resize(tasks);
  }

  // `friction`: a frictional law's spins, torques and history (FrictionPass); unread, and
  // null, for a frictionless law. A frictional law's first evaluation advances the stretches
  // (integrate/friction.hpp) and every evaluation adds torques.
  template <bool Observe, class Law>
  void find_and_add_in_team(const Particles<D>& particles, ConstArrays<D> velocity,
                            const VerletList<D>& list, double strain_rate, const Law& law,
                            MutableArrays<D> acceleration, StepObservables* observables,
                            const FrictionPass<D>* friction = nullptr) {
    run_phases_in_team(list, [&](std::uint32_t task) {
      find_task<Observe, false>(task, particles, velocity, list, strain_rate, law, acceleration,
                                observables, friction);
    });
  }

  template <bool Observe, class Law>
  void add_in_team(const Particles<D>& particles, ConstArrays<D> velocity,
                   const VerletList<D>& list, double strain_rate, const Law& law,
                   MutableArrays<D> acceleration, StepObservables* observables,
                   const FrictionPass<D>* friction = nullptr) const {
    run_phases_in_team(list, [&](std::uint32_t task) {
      apply_task<Observe>(task, particles, velocity, list, strain_rate, law, acceleration,
                          observables, friction);
    });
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

  // Visits every row in order: visit(i, first, last) with [first, last) the partners j > i of
  // grain i's contacts (each contact once, in its lower grain's row).
  template <class RowVisitor>
  void for_each_row(std::size_t grains, RowVisitor&& visit) const {
    for (std::size_t i = 0; i < grains; ++i) {
      visit(i, partner_.get() + row_begin_[i], partner_.get() + row_end_[i]);
    }
  }

  // visit(j) for the partners j > i of grain i's contacts (its row).
  template <class PartnerVisitor>
  void for_each_partner_above(std::size_t i, PartnerVisitor&& visit) const {
    for (std::uint32_t c = row_begin_[i]; c < row_end_[i]; ++c) visit(partner_[c]);
  }

  // visit(i, j, n_ij, overlap) for every contact, each once, row by row (stability analysis).
  template <class ContactVisitor>
  void for_each_contact(std::size_t grains, ContactVisitor&& visit) const {
    std::array<double, D> unit;
    for (std::size_t i = 0; i < grains; ++i) {
      for (std::uint32_t c = row_begin_[i]; c < row_end_[i]; ++c) {
        for (int d = 0; d < D; ++d) unit[d] = normal_[d][c];
        visit(static_cast<std::uint32_t>(i), partner_[c], unit, overlap_[c]);
      }
    }
  }

 private:
  template <bool Observe, bool AtRest, class Law>
  void find_and_apply_impl(const Particles<D>& particles, ConstArrays<D> velocity,
                           const VerletList<D>& list, double strain_rate, const Law& law,
                           MutableArrays<D> acceleration, StepObservables* observables) {
    prepare(particles.size(), list, Observe ? observables : nullptr);
    for_each_task(list, particles.size(), acceleration, [&](std::uint32_t task) {
      find_task<Observe, AtRest>(task, particles, velocity, list, strain_rate, law, acceleration,
                                 observables);
    });
  }

  // One task of the first evaluation: finds its rows' contacts and adds their forces.
  template <bool Observe, bool AtRest, class Law>
  void find_task(std::uint32_t task, const Particles<D>& particles, ConstArrays<D> velocity,
                 const VerletList<D>& list, double strain_rate, const Law& law,
                 MutableArrays<D> acceleration, StepObservables* observables,
                 const FrictionPass<D>* friction = nullptr) {
    constexpr bool kFrictional = contact::is_frictional_v<Law>;
    const auto& tasks = list.task_begin();
    const std::uint32_t* __restrict row = list.offsets().data();
    const std::uint32_t* __restrict neighbor = list.neighbors().data();
    const std::uint8_t* __restrict image = list.images().data();
    ConstArrays<D> shift;
    for (int d = 0; d < D; ++d) shift[d] = list.image_shifts()[d].data();
    const double* __restrict radius = particles.radius.data();
    const double inverse_mass = 1.0 / particles.mass;
    ConstArrays<D> position;
    for (int d = 0; d < D; ++d) position[d] = particles.position[d].data();
    std::uint32_t* __restrict partner = partner_.get();
    double* __restrict overlap = overlap_.get();
    std::array<double*, D> normal;
    ConstArrays<D> unit_vectors;
    for (int d = 0; d < D; ++d) unit_vectors[d] = normal[d] = normal_[d].get();
    // A task's contacts are packed from the slot of its first list entry: a row never has
    // more contacts than entries, so tasks cannot overlap.
    const std::uint32_t first_slot = row[tasks[task]];
    std::uint32_t slot = first_slot;
    // 1. Every entry is written to the next free slot (j, r_ij, and |r_ij|^2 in the overlap
    //    slot for now), and the slot advances only for a contact: no branch. A write after
    //    the last contact lands on a slot not beyond the entry's own, inside the task's range.
    for (std::uint32_t i = tasks[task]; i < tasks[task + 1]; ++i) {
      std::array<double, D> own_position;
      for (int d = 0; d < D; ++d) own_position[d] = position[d][i];
      const double own_radius = radius[i];
      row_begin_[i] = slot;
      for (std::uint32_t entry = row[i]; entry < row[i + 1]; ++entry) {
        const std::uint32_t j = neighbor[entry];
        const std::uint8_t code = image[entry];
        double squared = 0.0;
        for (int d = 0; d < D; ++d) {
          const double separation = own_position[d] - position[d][j] - shift[d][code];
          normal[d][slot] = separation;
          squared += separation * separation;
        }
        partner[slot] = j;
        if constexpr (kFrictional) entry_[slot] = entry;
        overlap[slot] = squared;
        const double contact_distance = own_radius + radius[j];
        slot += static_cast<std::uint32_t>(squared < contact_distance * contact_distance);
      }
      row_end_[i] = slot;
    }
    // 2. |r_ij| (into the overlap slot, until loop 3) and n_ij for all the task's contacts.
    //    gcc vectorises it as written (vsqrtpd, vdivpd on zmm in the release build); no
    //    `omp simd`, which clang turns into an error where it cannot vectorise (fuzz build).
    const std::uint32_t end_slot = slot;
    for (std::uint32_t c = first_slot; c < end_slot; ++c) {
      const double distance = std::sqrt(overlap[c]);
      const double inverse_distance = 1.0 / distance;
      for (int d = 0; d < D; ++d) normal[d][c] *= inverse_distance;
      overlap[c] = distance;
    }
    // 3. The forces; the overlap sigma_ij - |r_ij| replaces |r_ij| in its slot.
    ContactSums sums;
    for (std::uint32_t i = tasks[task]; i < tasks[task + 1]; ++i) {
      add_row_forces<Observe, true, AtRest>(i, partner, unit_vectors, overlap, radius, velocity,
                                            strain_rate, law, inverse_mass, acceleration, sums,
                                            friction);
    }
    if constexpr (Observe) observables->contact_parts[task] = sums;
  }

  // One task of a further evaluation, over the contacts its rows found.
  template <bool Observe, class Law>
  void apply_task(std::uint32_t task, const Particles<D>& particles, ConstArrays<D> velocity,
                  const VerletList<D>& list, double strain_rate, const Law& law,
                  MutableArrays<D> acceleration, StepObservables* observables,
                  const FrictionPass<D>* friction) const {
    const auto& tasks = list.task_begin();
    const double inverse_mass = 1.0 / particles.mass;
    const std::uint32_t* __restrict partner = partner_.get();
    const double* __restrict overlap = overlap_.get();
    ConstArrays<D> normal;
    for (int d = 0; d < D; ++d) normal[d] = normal_[d].get();
    const double* radius = particles.radius.data();
    ContactSums sums;
    for (std::uint32_t i = tasks[task]; i < tasks[task + 1]; ++i) {
      add_row_forces<Observe, false, false>(i, partner, normal, overlap, radius, velocity,
                                            strain_rate, law, inverse_mass, acceleration, sums,
                                            friction);
    }
    if constexpr (Observe) observables->contact_parts[task] = sums;
  }

  // The forces of row i's contacts (slots row_begin_[i] .. row_end_[i]): added to j one by one,
  // to i as one sum at the end of the row. FromDistance: the overlap slots hold |r_ij| (the
  // first evaluation), which this replaces by the overlap sigma_ij - |r_ij|. AtRest: zero
  // velocities, not read. Observe: the row's stress terms are added to `sums` at its end (summed
  // in a local first, which stays in registers: `sums` could alias the acceleration arrays).
  template <bool Observe, bool FromDistance, bool AtRest, class Law, class Overlaps>
  void add_row_forces(std::uint32_t i, const std::uint32_t* __restrict partner,
                      ConstArrays<D> normal, Overlaps overlap, const double* __restrict radius,
                      ConstArrays<D> velocity, double strain_rate, const Law& law,
                      double inverse_mass, MutableArrays<D> acceleration, ContactSums& sums,
                      const FrictionPass<D>* friction) const {
    if constexpr (contact::is_frictional_v<Law>) {
      static_assert(!AtRest, "a frictional law is minimised by its normal part (FIRE)");
      add_row_frictional_forces<Observe, FromDistance>(i, partner, normal, overlap, radius,
                                                       velocity, strain_rate, law, inverse_mass,
                                                       acceleration, sums, *friction);
      return;
    }
    std::array<double, D> own_velocity{}, force{};
    if constexpr (!AtRest) {
      for (int d = 0; d < D; ++d) own_velocity[d] = velocity[d][i];
    }
    const double own_radius = radius[i];
    ContactSums row_sums;
    for (std::uint32_t c = row_begin_[i]; c < row_end_[i]; ++c) {
      const std::uint32_t j = partner[c];
      std::array<double, D> unit;
      for (int d = 0; d < D; ++d) unit[d] = normal[d][c];
      const double contact_distance = own_radius + radius[j];
      double pair_overlap, distance;
      if constexpr (FromDistance) {
        distance = overlap[c];
        pair_overlap = contact_distance - distance;
        overlap[c] = pair_overlap;
      } else {
        pair_overlap = overlap[c];
        distance = contact_distance - pair_overlap;
      }
      double normal_velocity = 0.0;
      if constexpr (!AtRest) {
        normal_velocity = streaming_velocity(strain_rate, contact_distance, pair_overlap, unit);
        for (int d = 0; d < D; ++d) {
          normal_velocity += (own_velocity[d] - velocity[d][j]) * unit[d];
        }
      }
      const contact::ContactRecord record{pair_overlap, distance, own_radius, radius[j],
                                          normal_velocity};
      const contact::NormalForce f = law.evaluate(record);
      const double magnitude = (f.elastic + f.dissipative) * inverse_mass;
      for (int d = 0; d < D; ++d) {
        force[d] += magnitude * unit[d];
        acceleration[d][j] -= magnitude * unit[d];
      }
      if constexpr (Observe) add_stress_terms(law, f, record, unit, row_sums);
    }
    for (int d = 0; d < D; ++d) acceleration[d][i] += force[d];
    if constexpr (Observe) {
      row_sums.contacts = row_end_[i] - row_begin_[i];
      sums.add(row_sums);
    }
  }

  // add_row_forces for a frictional law (integrate/friction.hpp): the normal force as for any
  // law, plus the tangential force with its torques. FromDistance (the step's first evaluation)
  // also advances each contact's stretch from the pair's history and records the separation;
  // the pass with `commit` keeps the stretch a slide leaves.
  template <bool Observe, bool FromDistance, class Law, class Overlaps>
  void add_row_frictional_forces(std::uint32_t i, const std::uint32_t* __restrict partner,
                                 ConstArrays<D> normal, Overlaps overlap,
                                 const double* __restrict radius, ConstArrays<D> velocity,
                                 double strain_rate, const Law& law, double inverse_mass,
                                 MutableArrays<D> acceleration, ContactSums& sums,
                                 const FrictionPass<D>& friction) const {
    constexpr int S = FrictionPass<D>::S;
    using Spin = friction::Spin<D>;
    PairHistory<D, 2 * D>& history = *friction.history;
    const double inverse_inertia_mass = inverse_mass / Particles<D>::kInertiaFactor;
    std::array<double, D> own_velocity, force{};
    Spin own_spin, own_half_spin{}, torque{};
    for (int d = 0; d < D; ++d) own_velocity[d] = velocity[d][i];
    for (int a = 0; a < S; ++a) {
      own_spin[a] = friction.spin[a][i];
      if constexpr (FromDistance) own_half_spin[a] = friction.half_step_spin[a][i];
    }
    const double own_radius = radius[i];
    double own_translational_damping = 0.0, own_rotational_damping = 0.0;
    ContactSums row_sums;
    for (std::uint32_t c = row_begin_[i]; c < row_end_[i]; ++c) {
      const std::uint32_t j = partner[c];
      std::array<double, D> unit;
      for (int d = 0; d < D; ++d) unit[d] = normal[d][c];
      const double contact_distance = own_radius + radius[j];
      double pair_overlap, distance;
      if constexpr (FromDistance) {
        distance = overlap[c];
        pair_overlap = contact_distance - distance;
        overlap[c] = pair_overlap;
      } else {
        pair_overlap = overlap[c];
        distance = contact_distance - pair_overlap;
      }
      const friction::LeverArms arms = friction::lever_arms(own_radius, radius[j], pair_overlap);
      Spin other_spin;
      for (int a = 0; a < S; ++a) other_spin[a] = friction.spin[a][j];
      // v_i - v_j + gamma_dot r_ij,y e_x: the translational part of the contact velocity.
      std::array<double, D> translational;
      for (int d = 0; d < D; ++d) translational[d] = own_velocity[d] - velocity[d][j];
      translational[0] += strain_rate * distance * unit[1];
      double normal_velocity = 0.0;
      for (int d = 0; d < D; ++d) normal_velocity += translational[d] * unit[d];
      const std::array<double, D> tangential_velocity = friction::tangential_velocity<D>(
          translational, friction::contact_spin<D>(arms, own_spin, other_spin), unit);

      const std::uint32_t entry = entry_[c];
      if constexpr (FromDistance) {
        std::array<double, D> separation, stretch{};
        for (int d = 0; d < D; ++d) separation[d] = distance * unit[d];
        if (history.live(entry)) {
          std::array<double, D> before, previous_stretch;
          for (int d = 0; d < D; ++d) {
            previous_stretch[d] = history.values(d)[entry];
            before[d] = history.values(D + d)[entry];
          }
          Spin other_half_spin;
          for (int a = 0; a < S; ++a) other_half_spin[a] = friction.half_step_spin[a][j];
          stretch = friction::advance_stretch<D>(
              previous_stretch, before, separation,
              friction::contact_spin<D>(arms, own_half_spin, other_half_spin), unit, friction.dt);
        }
        for (int d = 0; d < D; ++d) {
          stretch_[d][c] = stretch[d];
          history.values(D + d)[entry] = separation[d];
        }
        history.touch(entry);
        const contact::ContactRecord geometry{pair_overlap, distance, own_radius, radius[j], 0.0};
        const double weight = Law::mode_weight(geometry);
        const double normal_damping = weight * law.mode_scale().damping;
        const double tangential_damping = weight * law.tangential_mode_scale().damping;
        const double largest = std::max(normal_damping, tangential_damping);
        own_translational_damping += largest;
        friction.translational_damping[j] += largest;
        own_rotational_damping += tangential_damping * arms.own * arms.own;
        friction.rotational_damping[j] += tangential_damping * arms.other * arms.other;
      }
      contact::TangentialRecord<D> tangential;
      tangential.velocity = tangential_velocity;
      for (int d = 0; d < D; ++d) tangential.stretch[d] = stretch_[d][c];

      const contact::ContactRecord record{pair_overlap, distance, own_radius, radius[j],
                                          normal_velocity};
      const contact::NormalForce f = law.evaluate(record);
      tangential.normal_force = f.elastic + f.dissipative;
      const contact::TangentialForce<D> ft = law.evaluate_tangential(record, tangential);
      if (friction.commit) {
        for (int d = 0; d < D; ++d) history.values(d)[entry] = ft.stretch[d];
      }
      std::array<double, D> pair_force;
      for (int d = 0; d < D; ++d) {
        const double tangential_force = ft.elastic[d] + ft.dissipative[d];
        pair_force[d] = tangential_force;
        const double a = ((f.elastic + f.dissipative) * unit[d] + tangential_force) * inverse_mass;
        force[d] += a;
        acceleration[d][j] -= a;
      }
      // tau_i = -a_i n x F_t, tau_j = -a_j n x F_t, over c m (FrictionPass).
      const Spin lever = friction::normal_cross<D>(unit, pair_force);
      for (int a = 0; a < S; ++a) {
        const double scaled = lever[a] * inverse_inertia_mass;
        torque[a] -= arms.own * scaled;
        friction.torque[a][j] -= arms.other * scaled;
      }
      if constexpr (Observe) {
        add_stress_terms(law, f, record, unit, row_sums);
        // r_x F_t,y: the tangential force's share of the shear virial (F_t is normal to r, so
        // it adds nothing to the trace); its spring's energy and the power it dissipates. The
        // grains lose -F_t . v_t; a sticking spring stores -F_el . v_t of it, the dashpot takes
        // the rest. A sliding contact's spring was stretched by s = v_t dt to xi, gaining
        // E(xi) - E(xi - s) = -F_el(xi) . s - (1/2) w kt |s|^2, while the grains felt
        // F_el(xi') + F_dis, and the cut to xi' took E(xi) - E(xi') out of it: per unit time
        // the step dissipates -F_t . v_t + F_el(xi) . v_t + (1/2) w kt |v_t|^2 dt
        // + (E(xi) - E(xi')) / dt, the grains' loss less the spring's gain.
        const double r_x = distance * unit[0];
        row_sums.elastic_xy += r_x * ft.elastic[1];
        row_sums.dissipative_xy += r_x * ft.dissipative[1];
        const double spring_energy = law.template tangential_energy<D>(record, ft.stretch);
        row_sums.elastic_energy += spring_energy;
        double power = 0.0;
        for (int d = 0; d < D; ++d) power -= ft.dissipative[d] * tangential_velocity[d];
        if (ft.sliding) {
          const double stiffness = Law::mode_weight(record) * law.tangential_mode_scale().stiffness;
          double speed_squared = 0.0;
          for (int d = 0; d < D; ++d) {
            power -= (stiffness * tangential.stretch[d] + ft.elastic[d]) * tangential_velocity[d];
            speed_squared += tangential_velocity[d] * tangential_velocity[d];
          }
          power += 0.5 * stiffness * speed_squared * friction.dt +
                   (law.template tangential_energy<D>(record, tangential.stretch) - spring_energy) /
                       friction.dt;
        }
        row_sums.dissipation += power;
        row_sums.sliding += ft.sliding ? 1 : 0;
      }
    }
    for (int d = 0; d < D; ++d) acceleration[d][i] += force[d];
    for (int a = 0; a < S; ++a) friction.torque[a][i] += torque[a];
    if constexpr (FromDistance) {
      friction.translational_damping[i] += own_translational_damping;
      friction.rotational_damping[i] += own_rotational_damping;
    }
    if constexpr (Observe) {
      row_sums.contacts = row_end_[i] - row_begin_[i];
      sums.add(row_sums);
    }
  }

  // gamma_dot r_x r_y / |r| = gamma_dot |r| n_x n_y, the normal part of the streaming velocity
  // difference, with |r| from the stored overlap: both passes use this one expression, so
  // they see the same value.
  static double streaming_velocity(double strain_rate, double contact_distance, double overlap,
                                   const std::array<double, D>& unit) {
    return strain_rate * (contact_distance - overlap) * unit[0] * unit[1];
  }

  // One contact's terms of the stress sums (paper eq. 7) and of the dissipated power.
  template <class Law>
  static void add_stress_terms(const Law& law, const contact::NormalForce& f,
                               const contact::ContactRecord& c, const std::array<double, D>& unit,
                               ContactSums& sums) {
    // r_x f_y = |r| n_x n_y |f|: the shear component of the pair virial.
    const double shear_factor = c.distance * unit[0] * unit[1];
    sums.elastic_xy += shear_factor * f.elastic;
    sums.dissipative_xy += shear_factor * f.dissipative;
    sums.virial_trace += (f.elastic + f.dissipative) * c.distance;
    sums.elastic_energy += law.energy(c);
    // The dashpot's force f_dis n_ij against the full relative velocity: -f_dis v_ij (eta v_ij^2
    // for the linear dashpot), the dissipation term of the energy balance W = D + dE
    // (tests/physics/energy_balance_test.cpp).
    sums.dissipation -= f.dissipative * c.normal_velocity;
    sums.max_overlap_ratio =
        std::max(sums.max_overlap_ratio, c.overlap / (2.0 * std::min(c.radius_i, c.radius_j)));
  }

  // Zeroes `values`, then runs body(task) for every task of `list`, phase after phase. With
  // several threads the zeroing and the tasks of each phase are shared statically; with one, a
  // plain loop runs the same tasks in the same order (an OpenMP region and its barriers have a
  // fixed cost even for a team of one: docs/performance.md).
  template <class TaskBody>
  static void for_each_task(const VerletList<D>& list, std::size_t n, MutableArrays<D> values,
                            TaskBody&& body) {
    auto zero = [&](std::size_t i) {
      for (int d = 0; d < D; ++d) values[d][i] = 0.0;
    };
    // One thread: one in all, or a nested region (an ensemble's sample), which runs inactive.
    if (!threads_available()) {
      for (std::size_t i = 0; i < n; ++i) zero(i);
      for (const std::vector<std::uint32_t>& phase : list.phases()) {
        for (const std::uint32_t task : phase) body(task);
      }
      return;
    }
#pragma omp parallel
    {
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < n; ++i) zero(i);
      for (const std::vector<std::uint32_t>& phase : list.phases()) {
#pragma omp for schedule(static)
        for (std::size_t k = 0; k < phase.size(); ++k) body(phase[k]);
      }
    }
  }

  // The tasks of `list`, phase after phase, shared among the threads of the enclosing team by
  // orphaned worksharing loops (their implicit barriers end each phase); outside any parallel
  // region one thread runs them all in the same order.
  template <class TaskBody>
  static void run_phases_in_team(const VerletList<D>& list, TaskBody&& body) {
    for (const std::vector<std::uint32_t>& phase : list.phases()) {
#pragma omp for schedule(static)
      for (std::size_t k = 0; k < phase.size(); ++k) body(phase[k]);
    }
  }

  // Slots for a list of `entries` (contacts never outnumber entries); grows only.
  void reserve(std::size_t grains, std::size_t entries, bool frictional = false) {
    row_begin_.resize(grains);
    row_end_.resize(grains);
    // Uninitialised storage: the pages of slots never written (a task's tail beyond its
    // contacts) are never touched, so they cost no resident memory.
    if (capacity_ < entries) {
      capacity_ = entries + entries / 8;
      partner_ = std::make_unique_for_overwrite<std::uint32_t[]>(capacity_);
      overlap_ = std::make_unique_for_overwrite<double[]>(capacity_);
      for (int d = 0; d < D; ++d) normal_[d] = std::make_unique_for_overwrite<double[]>(capacity_);
      friction_capacity_ = 0;
    }
    if (frictional && friction_capacity_ < capacity_) {
      friction_capacity_ = capacity_;
      entry_ = std::make_unique_for_overwrite<std::uint32_t[]>(capacity_);
      for (int d = 0; d < D; ++d) stretch_[d] = std::make_unique_for_overwrite<double[]>(capacity_);
    }
  }

  std::vector<std::uint32_t> row_begin_, row_end_;   // per grain: its contacts' slots
  std::size_t capacity_ = 0;                         // slots allocated
  std::unique_ptr<std::uint32_t[]> partner_;         // per slot: j
  std::array<std::unique_ptr<double[]>, D> normal_;  // per slot: n_ij
  std::unique_ptr<double[]> overlap_;  // per slot: sigma_ij - |r_ij| (within find_task first
                                       // |r_ij|^2, then |r_ij|)
  // Frictional laws only (prepare's `frictional`):
  std::size_t friction_capacity_ = 0;
  std::unique_ptr<std::uint32_t[]> entry_;            // per slot: its list entry
  std::array<std::unique_ptr<double[]>, D> stretch_;  // per slot: xi_n before a slide
};

// Contact forces / m in one call (find_and_apply), for callers that evaluate once per
// configuration (FIRE, tests). `contacts` is the caller's scratch.
template <bool Observe, int D, class Law>
void compute_contact_forces(const Particles<D>& particles, ConstArrays<D> velocity,
                            const VerletList<D>& list, double strain_rate, const Law& law,
                            MutableArrays<D> acceleration, StepObservables* observables,
                            ContactSet<D>& contacts) {
  contacts.template find_and_apply<Observe>(particles, velocity, list, strain_rate, law,
                                            acceleration, observables);
}

template <bool Observe, int D, class Law>
void compute_contact_forces(const Particles<D>& particles, ConstArrays<D> velocity,
                            const VerletList<D>& list, double strain_rate, const Law& law,
                            MutableArrays<D> acceleration, StepObservables* observables) {
  ContactSet<D> contacts;
  compute_contact_forces<Observe>(particles, velocity, list, strain_rate, law, acceleration,
                                  observables, contacts);
}

}  // namespace granrheo
