// Values kept per pair of grains while the pair stays in contact, carried across neighbor-list
// rebuilds (the frictional laws' tangential stretch, integrate/friction.hpp).
//
// The values live per list entry, so the pair loop reads them by the entry it visits. A pair's
// values are live while it was in contact at the last evaluation that found contacts (its
// entry's stamp equals the history's); a pair that leaves contact loses them, as a contact's
// spring is cut when the grains separate. A rebuild renumbers and reorders the grains and the
// entries, so save() keys the live values by the grains' creation ids before it and restore()
// finds each new entry's values after it. The values are vectors from j to i (odd under the
// exchange of the two grains): when a pair's lower index changes side, they change sign.
//
// The key of a pair is its two ids alone: the list's reach is below half the box, so a pair
// has at most one image in it, and a stretch carried across a Lees-Edwards image or a
// rebuild's wrap stays the same vector.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "core/particles.hpp"
#include "neighbor/verlet_list.hpp"

namespace granrheo {

template <int D, int K>
class PairHistory {
 public:
  static constexpr int kValues = K;

  // Entries for the list as it is now, none live (a new list, or a run's first step).
  void reset(const VerletList<D>& list) {
    const std::size_t entries = list.pair_entries();
    for (int k = 0; k < K; ++k) values_[k].assign(entries, 0.0);
    stamp_.assign(entries, 0);
    current_ = 1;
  }

  // The stamp of the evaluation now finding contacts: entries with the previous stamp hold the
  // live values. Called once per step, before the contacts are found.
  // The stamps are the low 32 bits of the evaluation count: a list is rebuilt long before they
  // could wrap around to an old entry's.
  void begin_evaluation() { ++current_; }
  bool live(std::size_t entry) const { return stamp_[entry] + 1u == stamp(); }
  // Whether an entry was in contact at the last evaluation (between steps: what the next one
  // will find live).
  bool kept(std::size_t entry) const { return stamp_[entry] == stamp(); }
  // Marks an entry in contact at this evaluation.
  void touch(std::size_t entry) { stamp_[entry] = stamp(); }

  // Whether the history has one slot per entry of `list` (a checkpoint's consistency check).
  bool fits(const VerletList<D>& list) const {
    for (int k = 0; k < K; ++k) {
      if (values_[k].size() != list.pair_entries()) return false;
    }
    return stamp_.size() == list.pair_entries();
  }

  double* values(int k) { return values_[k].data(); }
  const double* values(int k) const { return values_[k].data(); }

  // Before list.build: the live values keyed by the ids of their grains.
  void save(const VerletList<D>& list, const Particles<D>& particles) {
    saved_.clear();
    const auto& offsets = list.offsets();
    const auto& neighbors = list.neighbors();
    const std::size_t grains = particles.size();
    for (std::size_t i = 0; i < grains; ++i) {
      for (std::uint32_t entry = offsets[i]; entry < offsets[i + 1]; ++entry) {
        if (stamp_[entry] != stamp()) continue;
        Saved saved;
        const std::uint32_t a = particles.id[i];
        const std::uint32_t b = particles.id[neighbors[entry]];
        const bool swapped = a > b;
        saved.key = swapped ? pair_key(b, a) : pair_key(a, b);
        for (int k = 0; k < K; ++k) {
          saved.values[k] = swapped ? -values_[k][entry] : values_[k][entry];
        }
        saved_.push_back(saved);
      }
    }
    std::ranges::sort(saved_, {}, &Saved::key);
  }

  // After list.build: every new entry of a saved pair gets its values back (live), the others
  // start empty.
  void restore(const VerletList<D>& list, const Particles<D>& particles) {
    const std::size_t entries = list.pair_entries();
    for (int k = 0; k < K; ++k) values_[k].assign(entries, 0.0);
    stamp_.assign(entries, 0);
    const auto& offsets = list.offsets();
    const auto& neighbors = list.neighbors();
    const std::size_t grains = particles.size();
    for (std::size_t i = 0; i < grains && !saved_.empty(); ++i) {
      for (std::uint32_t entry = offsets[i]; entry < offsets[i + 1]; ++entry) {
        const std::uint32_t a = particles.id[i];
        const std::uint32_t b = particles.id[neighbors[entry]];
        const bool swapped = a > b;
        const std::uint64_t key = swapped ? pair_key(b, a) : pair_key(a, b);
        const auto found = std::ranges::lower_bound(saved_, key, {}, &Saved::key);
        if (found == saved_.end() || found->key != key) continue;
        stamp_[entry] = stamp();
        for (int k = 0; k < K; ++k) {
          values_[k][entry] = swapped ? -found->values[k] : found->values[k];
        }
      }
    }
  }

  // The persistent state, for checkpoints (one function for reading and writing).
  template <class Archive>
  void visit_state(Archive& archive) {
    for (int k = 0; k < K; ++k) archive("pair_history", values_[k]);
    archive("pair_history_stamp", stamp_);
    archive("pair_history_current", current_);
  }

 private:
  std::uint32_t stamp() const { return static_cast<std::uint32_t>(current_); }

  static std::uint64_t pair_key(std::uint32_t lower, std::uint32_t upper) {
    return (static_cast<std::uint64_t>(lower) << 32) | upper;
  }

  struct Saved {
    std::uint64_t key = 0;
    std::array<double, K> values{};
  };

  std::array<std::vector<double>, K> values_;
  std::vector<std::uint32_t> stamp_;  // per entry: the evaluation that last found it in contact
  std::uint64_t current_ = 1;
  std::vector<Saved> saved_;  // scratch of save() and restore(); keeps its capacity
};

}  // namespace granrheo
