// Contact network statistics: mean contact number without rattlers.
//
// A rattler is a grain with fewer than d + 1 contacts: it cannot be in mechanical equilibrium
// under repulsive normal forces, so it carries no stress. Removing one can turn a neighbor into
// a rattler, so removal is repeated until no grain changes. Z of the remaining (non-rattler)
// grains is what is compared with the isostatic value 2d.
#pragma once

#include <cstdint>
#include <vector>

#include "core/particles.hpp"
#include "integrate/contact_forces.hpp"
#include "neighbor/verlet_list.hpp"

namespace granrheo {

struct ContactNetwork {
  double contact_number_non_rattlers = 0.0;  // Z of non-rattlers
  std::size_t rattlers = 0;
};

// Buffers of analyse_contacts, kept by the caller so that output steps do not allocate.
struct ContactScratch {
  std::vector<int> contacts;          // per grain: contacts with non-rattlers
  std::vector<std::uint8_t> rattler;  // per grain
};

// The contact set holds each contact once (i < j). Each round counts, for every grain, its
// contacts with grains not yet marked, then marks the grains left with fewer than d + 1; it
// stops when a round marks none. Integer counts, so the result does not depend on any order.
template <int D>
ContactNetwork analyse_contacts(std::size_t grains, const ContactSet<D>& contact_set,
                                ContactScratch& scratch) {
  std::vector<int>& contacts = scratch.contacts;
  std::vector<std::uint8_t>& rattler = scratch.rattler;
  rattler.assign(grains, 0);
  bool changed = true;
  while (changed) {
    contacts.assign(grains, 0);
    contact_set.for_each(grains, [&](std::size_t i, std::uint32_t j) {
      if (rattler[i] || rattler[j]) return;
      ++contacts[i];
      ++contacts[j];
    });
    changed = false;
    for (std::size_t i = 0; i < grains; ++i) {
      if (!rattler[i] && contacts[i] < D + 1) {
        rattler[i] = 1;
        changed = true;
      }
    }
  }
  ContactNetwork network;
  std::int64_t total = 0;
  for (std::size_t i = 0; i < grains; ++i) {
    if (rattler[i]) {
      ++network.rattlers;
    } else {
      total += contacts[i];
    }
  }
  const std::size_t kept = grains - network.rattlers;
  network.contact_number_non_rattlers =
      kept == 0 ? 0.0 : static_cast<double>(total) / static_cast<double>(kept);
  return network;
}

// The same at the particles' positions with `list` (finds the contacts first).
template <int D>
ContactNetwork analyse_contacts(const Particles<D>& particles, const VerletList<D>& list) {
  ContactSet<D> contact_set;
  std::array<std::vector<double>, D> zeros, forces;
  ConstArrays<D> velocity;
  MutableArrays<D> acceleration;
  for (int d = 0; d < D; ++d) {
    zeros[d].assign(particles.size(), 0.0);
    forces[d].assign(particles.size(), 0.0);
    velocity[d] = zeros[d].data();
    acceleration[d] = forces[d].data();
  }
  contact_set.template find_and_apply<false>(
      particles, velocity, list, 0.0, contact::spring_dashpot(1.0, 0.0), acceleration, nullptr);
  ContactScratch scratch;
  return analyse_contacts<D>(particles.size(), contact_set, scratch);
}

}  // namespace granrheo
