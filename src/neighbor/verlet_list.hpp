// Shear-aware Verlet neighbor list built from a cell list in sheared coordinates.
//
// The list is a *half* list in compressed-row form: every pair within reach is stored once, in
// the row of its lower index, neighbors[offsets[i] .. offsets[i+1]) holding the grains j > i.
// Grains are sorted by cell at each build, so rows are contiguous in space. Every entry stores
// the periodic image of j as a one-byte code; the image's displacement is looked up in a table
// refreshed once per step (`update_images`), so the pair loop never calls round() for a
// minimum image.
//
// Deterministic parallel force sums (any thread count, same bits): a pair's force is added to
// both of its grains, so two threads must never work on rows whose pairs share a grain. The
// rows are cut into tasks of whole layers of cells along the last axis (z in 3D, y in 2D); a
// layer's pairs reach only the layers next to it, so tasks that are not neighbors (cyclically)
// touch disjoint grains. `phases()` holds two phases, the even and the odd tasks (split_tasks and
// phases_for say why they never share a grain); the phases run one after another and the tasks
// of a phase in parallel.
// The order in which any grain receives its terms is then fixed by the phase, task, row and
// entry order alone, whatever thread runs which task.
//
// Positions are not wrapped between builds: a pair keeps its image while the grains cross the
// box faces, and the Lees-Edwards offset enters the table continuously as
// (gamma(t) - gamma_build) L_y, so any accumulated strain (also gamma > 1) is exact.
//
// Rebuild criterion, in the co-moving frame: with u the largest peculiar (non-affine)
// displacement of any grain at any time since the build and Gamma = integral |dgamma| the strain
// traversed since the build, a pair at distance r < sigma_ij now was at most
//   r + 2 u + Gamma (sigma_ij + 2 u)
// apart at the build (the affine flow moves a pair by dgamma * r_y with |r_y| <= sigma_ij + 2u).
// So the list, which holds all pairs with r < sigma_ij + skin at the build, stays complete while
//   2 u + Gamma (sigma_max + 2 u) < skin.
// Lab-frame displacements would count the affine flow gamma_dot y dt, about 0.1 per step near
// the top of the box in the paper's runs, and force a rebuild nearly every step.
#pragma once

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/particles.hpp"
#include "space/lees_edwards.hpp"

namespace granrheo {

template <int D>
class VerletList {
 public:
  // Codes cover 3 x 3 x 3 images; in 2D only those with a zero z image occur.
  static constexpr int kImageCodes = 27;

  VerletList(double max_contact_distance, double skin)
      : max_contact_distance_(max_contact_distance), skin_(skin) {}

  double skin() const { return skin_; }
  std::int64_t builds() const { return builds_; }
  std::size_t pair_entries() const { return neighbors_.size(); }

  // Wraps the grains into the primary sheared cell, reorders them by cell for memory locality,
  // and builds the list. Resets the displacement tracking.
  void build(Particles<D>& particles, const LeesEdwards<D>& boundary) {
    check_box(boundary);
    check_finite(particles);
    boundary.wrap(particles);
    bin_and_sort(particles, boundary);
    split_tasks();
    fill_list(particles, boundary);
    build_strain_ = boundary.strain();
    build_tilt_ = boundary.tilt();
    strain_traversed_ = 0.0;
    scale_since_build_ = 1.0;
    max_displacement_ = 0.0;
    for (int d = 0; d < D; ++d) displacement_[d].assign(particles.size(), 0.0);
    ++builds_;
    update_images(boundary);
  }

  // Image displacement table for the boundary's current strain (once per step).
  void update_images(const LeesEdwards<D>& boundary) {
    const Box<D>& box = boundary.box();
    const double streaming_offset =
        build_tilt_ * box.length[1] + (boundary.strain() - build_strain_) * box.length[1];
    for (int code = 0; code < kImageCodes; ++code) {
      const std::array<int, 3> image = decode(code);
      image_shift_[0][code] = image[0] * box.length[0] + image[1] * streaming_offset;
      for (int d = 1; d < D; ++d) image_shift_[d][code] = image[d] * box.length[d];
    }
  }

  // Records one drift: peculiar displacement of grain i this step (called from the
  // integrator's drift loop through `displacement_arrays`) and the strain increment.
  std::array<std::vector<double>, D>& displacement_arrays() { return displacement_; }
  void record_strain_increment(double strain_increment) {
    strain_traversed_ += std::abs(strain_increment);
  }
  // Records an affine scaling of the box and every position by `factor` (a compression,
  // protocol/compression.hpp): the tracked displacements are scaled with the positions, so that
  // they stay r - F r_build for the product F of the factors since the build, and a pair listed
  // as out of reach (|r_build| >= cutoff) is now at least F cutoff - 2u apart. Not in the
  // checkpoint: compressions take none, and a shear run's F is 1.
  void record_scaling(double factor) {
    for (int d = 0; d < D; ++d) {
      for (double& u : displacement_[d]) u *= factor;
    }
    scale_since_build_ *= factor;
  }
  // The bound below needs the largest displacement over the list's life, not only the current
  // one (a grain may move out and back), so the running maximum is kept.
  void set_max_displacement(double value) {
    max_displacement_ = std::max(max_displacement_, value);
  }

  bool needs_rebuild() const {
    const double u = max_displacement_;
    const double reach = 2.0 * u + strain_traversed_ * (max_contact_distance_ + 2.0 * u) +
                         (1.0 - scale_since_build_) * list_cutoff();
    // Written so that a NaN displacement also asks for a rebuild (and is caught there).
    return !(reach < skin_);
  }

  // The list's persistent state, for checkpoints (one function for reading and writing). The
  // list itself is stored, not rebuilt on restart: a rebuild would reorder the grains and the
  // force sums, and the continued run would differ in the last bits. Cell bins and the image
  // table are scratch, recomputed at the next build and step.
  template <class Archive>
  void visit_state(Archive& archive) {
    archive("list_offsets", offsets_);
    archive("list_neighbors", neighbors_);
    archive("list_images", images_);
    archive("list_task_begin", task_begin_);
    phases_ = phases_for(task_begin_.empty() ? 0 : task_begin_.size() - 1);
    archive("list_build_strain", build_strain_);
    archive("list_build_tilt", build_tilt_);
    archive("list_strain_traversed", strain_traversed_);
    archive("list_max_displacement", max_displacement_);
    archive("list_builds", builds_);
    for (int d = 0; d < D; ++d) archive("list_displacement", displacement_[d]);
  }

  // Rows [task_begin[t], task_begin[t+1]) form task t; phases()[p] lists the tasks of phase p
  // (see the header comment).
  const std::vector<std::uint32_t>& task_begin() const { return task_begin_; }
  const std::vector<std::vector<std::uint32_t>>& phases() const { return phases_; }

  // Raw views for the pair loop.
  const std::vector<std::uint32_t>& offsets() const { return offsets_; }
  const std::vector<std::uint32_t>& neighbors() const { return neighbors_; }
  const std::vector<std::uint8_t>& images() const { return images_; }
  const std::array<std::array<double, 27>, D>& image_shifts() const { return image_shift_; }

  // r_i - r_j for list entry `entry` of grain i.
  Vec<D> separation(const Particles<D>& particles, std::size_t i, std::size_t entry) const {
    const std::uint32_t j = neighbors_[entry];
    const std::uint8_t code = images_[entry];
    Vec<D> r;
    for (int d = 0; d < D; ++d) {
      r[d] = particles.position[d][i] - particles.position[d][j] - image_shift_[d][code];
    }
    return r;
  }

 private:
  static constexpr std::array<int, 3> decode(int code) {
    return {code % 3 - 1, (code / 3) % 3 - 1, code / 9 - 1};
  }
  static constexpr std::uint8_t encode(const std::array<int, 3>& image) {
    return static_cast<std::uint8_t>((image[0] + 1) + 3 * (image[1] + 1) + 9 * (image[2] + 1));
  }

  // Nearest multiple of `length` to a separation of two wrapped coordinates (|separation| <
  // length), by comparison: std::round in this loop costs more than the distance test.
  static int nearest_period(double separation, double length) {
    return separation > 0.5 * length ? 1 : (separation < -0.5 * length ? -1 : 0);
  }

  double list_cutoff() const { return max_contact_distance_ + skin_; }

  // Cell width along x in sheared coordinates: a pair with |dx|, |dy| < r_c has
  // |ds| = |dx - tilt dy| < r_c (1 + |tilt|), and |tilt| <= L_x / (2 L_y).
  double cell_width(const Box<D>& box, int d) const {
    return d == 0 ? list_cutoff() * (1.0 + 0.5 * box.length[0] / box.length[1]) : list_cutoff();
  }

  void check_box(const LeesEdwards<D>& boundary) const {
    const Box<D>& box = boundary.box();
    for (int d = 0; d < D; ++d) {
      if (box.length[d] < 2.0 * cell_width(box, d)) {
        throw std::invalid_argument("box edge " + std::to_string(box.length[d]) +
                                    " is shorter than twice the neighbor " + "reach " +
                                    std::to_string(cell_width(box, d)) + ": use more grains");
      }
    }
  }

  static void check_finite(const Particles<D>& particles) {
    for (int d = 0; d < D; ++d) {
      for (double coordinate : particles.position[d]) {
        if (!std::isfinite(coordinate)) {
          throw std::runtime_error("simulation blew up: a grain position is not finite");
        }
      }
    }
  }

  void bin_and_sort(Particles<D>& particles, const LeesEdwards<D>& boundary) {
    const Box<D>& box = boundary.box();
    const std::size_t n = particles.size();
    std::size_t total_cells = 1;
    // A dilute system would ask for far more cells than grains: wider cells are still correct
    // (only fewer is wrong), so the count per axis is capped at about (8 N)^(1/D), at least 3.
    const double cap = std::max(3.0, std::floor(std::pow(8.0 * static_cast<double>(n), 1.0 / D)));
    for (int d = 0; d < D; ++d) {
      const double cells = std::floor(box.length[d] / cell_width(box, d));
      cells_per_dim_[d] = static_cast<int>(std::clamp(cells, 1.0, cap));
      total_cells *= static_cast<std::size_t>(cells_per_dim_[d]);
    }
    cell_of_.resize(n);
    for (std::size_t i = 0; i < n; ++i) cell_of_[i] = cell_index(particles, boundary, i);
    // Counting sort by cell: cell_start_[c] .. cell_start_[c+1] are the grains of cell c.
    cell_start_.assign(total_cells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++cell_start_[cell_of_[i] + 1];
    for (std::size_t c = 0; c < total_cells; ++c) cell_start_[c + 1] += cell_start_[c];
    order_.resize(n);
    cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      order_[cursor_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
    particles.permute(order_, scratch_, scratch_id_);
    for (std::size_t k = 0; k < n; ++k) scratch_id_[k] = cell_of_[order_[k]];
    cell_of_.swap(scratch_id_);
  }

  std::uint32_t cell_index(const Particles<D>& particles, const LeesEdwards<D>& boundary,
                           std::size_t i) const {
    const Box<D>& box = boundary.box();
    std::uint32_t index = 0;
    for (int d = D - 1; d >= 0; --d) {
      double coordinate = particles.position[d][i];
      if (d == 0) coordinate -= boundary.tilt() * particles.position[1][i];
      int cell = static_cast<int>(coordinate / box.length[d] * cells_per_dim_[d]);
      cell = std::clamp(cell, 0, cells_per_dim_[d] - 1);
      index =
          index * static_cast<std::uint32_t>(cells_per_dim_[d]) + static_cast<std::uint32_t>(cell);
    }
    return index;
  }

  // Neighbor cells of one cell along one dimension: c-1, c, c+1 (periodic), or every cell once
  // when there are fewer than three.
  int neighbor_cells(int dimension, int cell, std::array<int, 3>& out) const {
    const int count = cells_per_dim_[dimension];
    if (count < 3) {
      for (int c = 0; c < count; ++c) out[c] = c;
      return count;
    }
    out = {(cell + count - 1) % count, cell, (cell + 1) % count};
    return 3;
  }

  // A run of consecutive cells, [first_cell, last_cell]: their grains are one contiguous range.
  struct CellRun {
    std::uint32_t first_cell = 0;
    std::uint32_t last_cell = 0;
  };

  // The cells next to `cell` (itself included), each once, as runs along x (the fastest index
  // of the cell order): up to 9 runs in 3D, 3 in 2D, more where x wraps. Their grains are the
  // candidates of every grain of `cell`.
  int stencil(std::uint32_t cell, std::array<CellRun, 27>& out) const {
    std::array<int, D> own_cell;
    for (int d = 0; d < D; ++d) {
      own_cell[d] = static_cast<int>(cell % static_cast<std::uint32_t>(cells_per_dim_[d]));
      cell /= static_cast<std::uint32_t>(cells_per_dim_[d]);
    }
    std::array<std::array<int, 3>, D> candidates;
    std::array<int, D> candidate_count;
    int rows = 1;
    for (int d = 0; d < D; ++d) {
      candidate_count[d] = neighbor_cells(d, own_cell[d], candidates[d]);
      if (d > 0) rows *= candidate_count[d];
    }
    // The x cells in increasing order (at most three: insertion sort).
    std::array<int, 3> x_cells = candidates[0];
    for (int k = 1; k < candidate_count[0]; ++k) {
      for (int m = k; m > 0 && x_cells[m - 1] > x_cells[m]; --m)
        std::swap(x_cells[m - 1], x_cells[m]);
    }
    int runs = 0;
    for (int row = 0; row < rows; ++row) {
      int remainder = row;
      std::uint32_t base = 0;
      std::uint32_t stride = static_cast<std::uint32_t>(cells_per_dim_[0]);
      for (int d = 1; d < D; ++d) {
        const int pick = remainder % candidate_count[d];
        remainder /= candidate_count[d];
        base += static_cast<std::uint32_t>(candidates[d][pick]) * stride;
        stride *= static_cast<std::uint32_t>(cells_per_dim_[d]);
      }
      // Sorted x cells merge into runs of consecutive indices.
      for (int k = 0; k < candidate_count[0]; ++k) {
        const auto x = static_cast<std::uint32_t>(x_cells[k]);
        if (k > 0 && x == out[runs - 1].last_cell - base + 1) {
          ++out[runs - 1].last_cell;
        } else {
          out[runs++] = {base + x, base + x};
        }
      }
    }
    return runs;
  }

  // Appends every j > i within the per-pair list cutoff sigma_ij + skin of grain i, with its
  // image code. The distance test runs over contiguous ranges of grains with a branch-free
  // minimum image (the compiler vectorises it, see `block_hits_`); only the few hits are then
  // encoded.
  void collect_row(const Particles<D>& particles, const Box<D>& box, double tilt, std::size_t i,
                   const std::array<CellRun, 27>& runs, int run_count,
                   std::vector<std::uint32_t>& out_neighbors, std::vector<std::uint8_t>& out_images,
                   std::vector<std::uint64_t>& hits) const {
    const double* __restrict sheared = scratch_.data();
    const double* __restrict radius = particles.radius.data();
    const double* __restrict y = particles.position[1].data();
    const double* __restrict z = particles.position[D - 1].data();
    const double own_sheared = sheared[i];
    const double own_y = y[i];
    const double own_z = z[i];
    const double own_reach = radius[i] + skin_;
    const double length_x = box.length[0], length_y = box.length[1], length_z = box.length[D - 1];
    std::uint64_t* __restrict hit = hits.data();
    for (int k = 0; k < run_count; ++k) {
      // Half list: only j > i; grains are sorted by cell, so a run's lower part is skipped.
      const std::uint32_t first =
          std::max(cell_start_[runs[k].first_cell], static_cast<std::uint32_t>(i + 1));
      const std::uint32_t last = cell_start_[runs[k].last_cell + 1];
      if (first >= last) continue;
      const std::uint32_t count = last - first;
      if (hits.size() < count) {
        hits.resize(count);
        hit = hits.data();
      }
      // Minimum image in sheared coordinates, where the Lees-Edwards box is simply periodic:
      // each wrapped difference is shifted by one period when it exceeds half of it.
      const double* __restrict run_y = y + first;
      const double* __restrict run_z = z + first;
      const double* __restrict run_sheared = sheared + first;
      const double* __restrict run_radius = radius + first;
      for (std::size_t m = 0; m < count; ++m) {
        double dy = own_y - run_y[m];
        dy += (dy < -0.5 * length_y ? length_y : 0.0) - (dy > 0.5 * length_y ? length_y : 0.0);
        double ds = own_sheared - run_sheared[m];
        ds += (ds < -0.5 * length_x ? length_x : 0.0) - (ds > 0.5 * length_x ? length_x : 0.0);
        const double dx = ds + tilt * dy;
        double distance_squared = dx * dx + dy * dy;
        if constexpr (D == 3) {
          double dz = own_z - run_z[m];
          dz += (dz < -0.5 * length_z ? length_z : 0.0) - (dz > 0.5 * length_z ? length_z : 0.0);
          distance_squared += dz * dz;
        }
        const double reach = own_reach + run_radius[m];
        hit[m] = static_cast<std::uint64_t>(distance_squared < reach * reach);
      }
      for (std::uint32_t m = 0; m < count; ++m) {
        if (!hit[m]) continue;
        const std::uint32_t j = first + m;
        std::array<int, 3> image{0, 0, 0};
        image[0] = nearest_period(own_sheared - sheared[j], length_x);
        for (int d = 1; d < D; ++d) {
          image[d] =
              nearest_period(particles.position[d][i] - particles.position[d][j], box.length[d]);
        }
        out_neighbors.push_back(j);
        out_images.push_back(encode(image));
      }
    }
  }

  // Tasks of whole layers of cells along the last axis: an even number T of them, one layer
  // each except the last, which takes the two or three layers left over (T = layers - 1 or
  // layers - 2). With fewer than five layers all rows form a single task.
  void split_tasks() {
    const std::size_t layers = static_cast<std::size_t>(cells_per_dim_[D - 1]);
    const std::size_t cells_per_layer = (cell_start_.size() - 1) / layers;
    task_begin_.clear();
    if (layers < 5) {
      task_begin_ = {0, cell_start_.back()};
    } else {
      const std::size_t tasks = layers % 2 == 1 ? layers - 1 : layers - 2;
      for (std::size_t layer = 0; layer < tasks; ++layer) {
        task_begin_.push_back(cell_start_[layer * cells_per_layer]);
      }
      task_begin_.push_back(cell_start_.back());
    }
    phases_ = phases_for(task_begin_.size() - 1);
  }

  // Two phases, the even tasks and the odd ones. A row's pairs reach its own layer and the next
  // one, and the rows of layer 0 also reach the last layer (the half list keeps a pair in the
  // row of its lower index), so task t touches its layers and the first layer of task t + 1,
  // and task 0 also the last layer. Two tasks of one parity are never adjacent, and the last
  // layer, which task 0 touches, is not the first layer of the last task (that task has at
  // least two layers), which task T - 2 touches: no two tasks of a phase share a grain. Two
  // threads split a phase's T / 2 tasks evenly when 4 divides T (the paper's N = 4000 in 3D has
  // nine layers: eight tasks, two phases of four), 3 : 2 tasks at T = 10. A function of the task
  // count alone; a count split_tasks never makes (a restored list is checked for it, see
  // io/checkpoint.cpp) gets one phase per task, which is race-free for any layout.
  static std::vector<std::vector<std::uint32_t>> phases_for(std::size_t tasks) {
    std::vector<std::vector<std::uint32_t>> phases;
    if (tasks >= 4 && tasks % 2 == 0) {
      phases.resize(2);
      for (std::size_t task = 0; task < tasks; ++task) {
        phases[task % 2].push_back(static_cast<std::uint32_t>(task));
      }
    } else {
      for (std::size_t task = 0; task < tasks; ++task) {
        phases.push_back({static_cast<std::uint32_t>(task)});
      }
    }
    return phases;
  }

  // One scan over the candidates: each thread collects a contiguous block of grains into its
  // own buffer, and the blocks are then copied in grain order. Every grain's entries come in
  // the fixed cell order, so the list is the same for any thread count. (Counting first and
  // filling second would scan the candidates twice.)
  void fill_list(const Particles<D>& particles, const LeesEdwards<D>& boundary) {
    const std::size_t n = particles.size();
    const Box<D>& box = boundary.box();
    const double tilt = boundary.tilt();
    scratch_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      scratch_[i] = particles.position[0][i] - tilt * particles.position[1][i];
    }
    offsets_.assign(n + 1, 0);
    block_neighbors_.resize(static_cast<std::size_t>(omp_get_max_threads()));
    block_images_.resize(block_neighbors_.size());
    block_hits_.resize(block_neighbors_.size());
#pragma omp parallel
    {
      const auto thread = static_cast<std::size_t>(omp_get_thread_num());
      const auto threads = static_cast<std::size_t>(omp_get_num_threads());
      const std::size_t begin = n * thread / threads;
      const std::size_t end = n * (thread + 1) / threads;
      // The first block goes straight into the list (it starts at entry 0), so one thread needs
      // no second copy of the list.
      std::vector<std::uint32_t>& block_neighbors =
          thread == 0 ? neighbors_ : block_neighbors_[thread];
      std::vector<std::uint8_t>& block_images = thread == 0 ? images_ : block_images_[thread];
      block_neighbors.clear();
      block_images.clear();
      std::array<CellRun, 27> cells{};
      int cell_count = 0;
      std::uint32_t stencil_cell = ~0u;
      for (std::size_t i = begin; i < end; ++i) {
        // Grains are sorted by cell: the stencil changes only at a cell boundary.
        if (cell_of_[i] != stencil_cell) {
          stencil_cell = cell_of_[i];
          cell_count = stencil(stencil_cell, cells);
        }
        const std::size_t before = block_neighbors.size();
        collect_row(particles, box, tilt, i, cells, cell_count, block_neighbors, block_images,
                    block_hits_[thread]);
        offsets_[i + 1] = static_cast<std::uint32_t>(block_neighbors.size() - before);
      }
#pragma omp barrier
#pragma omp single
      {
        for (std::size_t i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
        neighbors_.resize(offsets_[n]);
        images_.resize(offsets_[n]);
      }
      if (thread != 0) {
        std::copy(block_neighbors.begin(), block_neighbors.end(),
                  neighbors_.begin() + offsets_[begin]);
        std::copy(block_images.begin(), block_images.end(), images_.begin() + offsets_[begin]);
      }
    }
  }

  double max_contact_distance_;
  double skin_;
  double build_strain_ = 0.0;
  double build_tilt_ = 0.0;
  double strain_traversed_ = 0.0;
  double scale_since_build_ = 1.0;  // product of record_scaling's factors since the build
  double max_displacement_ = 0.0;
  std::int64_t builds_ = 0;
  std::array<int, D> cells_per_dim_{};
  std::vector<std::uint32_t> cell_of_, cell_start_, cursor_, order_, scratch_id_;
  // The reordering's scratch, then (in fill_list) x - tilt y of each grain at the build.
  std::vector<double> scratch_;
  // Per-thread scratch of collect_row: one flag per candidate, as wide as the doubles it is
  // computed from, so that the vectorised test runs 4 or 8 candidates at a time (with byte
  // flags gcc vectorises 32 or 64 candidates at a time, more than a run holds, and the short
  // runs all took the scalar remainder loop: the 3D build took 1.5x longer).
  std::vector<std::vector<std::uint64_t>> block_hits_;
  std::vector<std::uint32_t> offsets_, neighbors_;
  std::vector<std::uint8_t> images_;
  std::vector<std::uint32_t> task_begin_;
  std::vector<std::vector<std::uint32_t>> phases_;
  std::vector<std::vector<std::uint32_t>> block_neighbors_;  // per-thread scratch of fill_list
  std::vector<std::vector<std::uint8_t>> block_images_;
  std::array<std::vector<double>, D> displacement_;
  std::array<std::array<double, 27>, D> image_shift_{};
};

}  // namespace granrheo
