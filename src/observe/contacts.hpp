// Contact network statistics: mean contact number without rattlers.
//
// A rattler is a grain with fewer contacts than stable_contacts (below): d + 1 without friction,
// 2 with it (mu > 0); it cannot be in mechanical equilibrium, so it carries no stress. Removing one
// can turn a neighbor into a rattler, so removal is repeated until no grain changes. Z of the
// remaining (non-rattler) grains is what is compared with the isostatic value 2d.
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
  std::vector<std::uint32_t> degree;   // per grain: contacts with grains not (yet) rattlers
  std::vector<std::uint32_t> offsets;  // per grain: start of its partners below in `below`
  std::vector<std::uint32_t> below;    // the partners i < j of every grain j, each contact once
  std::vector<std::uint32_t> queue;    // rattlers whose partners are still to be updated
  std::vector<std::uint8_t> rattler;   // per grain
};

// The fewest contacts that can hold a grain under `law`. Without friction, d + 1: the forces are
// normal and repulsive, and d of them balance only if they are linearly dependent, which a
// disordered packing does not give. With friction (mu > 0), 2: two contact forces along the
// chord between the contact points balance each other and their torques
// (R n1 x F + R n2 x (-F) = 0 for F along n1 - n2), and lie in both friction cones when the
// chord is within atan(mu) of the normals (the same angle at both ends).
template <int D, class Law>
constexpr std::uint32_t stable_contacts(const Law& law) {
  if constexpr (contact::is_frictional_v<Law>) {
    return law.tangential.mu > 0.0 ? 2 : D + 1;
  } else {
    return D + 1;
  }
}

// The contact set holds each contact once (i < j), in its lower grain's row, which gives every
// grain its partners above; its partners below are gathered first (one pass counts them, a
// second fills them in). Then every grain with fewer than `stable` contacts (stable_contacts of
// the law) is marked and queued; taking a rattler from the queue lowers its partners' counts
// (above from its row, below from the gathered ones), which may mark and queue them in turn.
// This peels the network to its k-core (k = stable) in time proportional to the contacts; the
// remaining counts are the contacts among non-rattlers. Integer counts, so the result does not
// depend on any order.
template <int D>
ContactNetwork analyse_contacts(std::size_t grains, const ContactSet<D>& contact_set,
                                ContactScratch& scratch, std::uint32_t stable = D + 1) {
  std::vector<std::uint32_t>& degree = scratch.degree;
  std::vector<std::uint32_t>& offsets = scratch.offsets;
  std::vector<std::uint32_t>& below = scratch.below;
  std::vector<std::uint32_t>& queue = scratch.queue;
  std::vector<std::uint8_t>& rattler = scratch.rattler;
  // offsets[j + 1] counts j's partners below; degree[i] starts with i's row, added once per row
  // (one increment in memory per contact made a chain of dependent read-modify-writes on i).
  degree.resize(grains);
  offsets.assign(grains + 1, 0);
  contact_set.for_each_row(
      grains, [&](std::size_t i, const std::uint32_t* first, const std::uint32_t* last) {
        degree[i] = static_cast<std::uint32_t>(last - first);
        for (const std::uint32_t* j = first; j != last; ++j) ++offsets[*j + 1];
      });
  for (std::size_t i = 0; i < grains; ++i) {
    degree[i] += offsets[i + 1];
    offsets[i + 1] += offsets[i];
  }
  below.resize(offsets[grains]);
  queue.assign(offsets.begin(), offsets.end() - 1);  // fill cursors, reused as the queue below
  contact_set.for_each_row(
      grains, [&](std::size_t i, const std::uint32_t* first, const std::uint32_t* last) {
        for (const std::uint32_t* j = first; j != last; ++j) {
          below[queue[*j]++] = static_cast<std::uint32_t>(i);
        }
      });
  rattler.assign(grains, 0);
  queue.clear();
  for (std::size_t i = 0; i < grains; ++i) {
    if (degree[i] < stable) {
      rattler[i] = 1;
      queue.push_back(static_cast<std::uint32_t>(i));
    }
  }
  auto lose_partner = [&](std::uint32_t partner) {
    if (rattler[partner]) return;
    if (--degree[partner] < stable) {
      rattler[partner] = 1;
      queue.push_back(partner);
    }
  };
  for (std::size_t next = 0; next < queue.size(); ++next) {
    const std::uint32_t removed = queue[next];
    contact_set.for_each_partner_above(removed, lose_partner);
    for (std::uint32_t k = offsets[removed]; k < offsets[removed + 1]; ++k) lose_partner(below[k]);
  }
  ContactNetwork network;
  std::int64_t total = 0;
  for (std::size_t i = 0; i < grains; ++i) {
    if (rattler[i]) {
      ++network.rattlers;
    } else {
      total += degree[i];
    }
  }
  const std::size_t kept = grains - network.rattlers;
  network.contact_number_non_rattlers =
      kept == 0 ? 0.0 : static_cast<double>(total) / static_cast<double>(kept);
  return network;
}

// The same at the particles' positions with `list` (finds the contacts first).
template <int D>
ContactNetwork analyse_contacts(const Particles<D>& particles, const VerletList<D>& list,
                                std::uint32_t stable = D + 1) {
  ContactSet<D> contact_set;
  std::array<std::vector<double>, D> forces;
  MutableArrays<D> acceleration;
  for (int d = 0; d < D; ++d) {
    forces[d].assign(particles.size(), 0.0);
    acceleration[d] = forces[d].data();
  }
  // Contacts are geometric (overlap > 0): any law finds the same; its forces are not used.
  contact_set.find_and_apply_at_rest(particles, list, contact::spring_dashpot(1.0, 0.0),
                                     acceleration);
  ContactScratch scratch;
  return analyse_contacts<D>(particles.size(), contact_set, scratch, stable);
}

}  // namespace granrheo
