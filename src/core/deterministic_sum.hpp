// Sums over grains that give the same bits for any thread count.
//
// An OpenMP reduction adds partial sums in an order that depends on the number of threads.
// Here the range is cut into fixed blocks (independent of the thread count), each block is
// summed in index order, and the block sums are added in block order.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "core/threads.hpp"

namespace granrheo {

inline constexpr std::size_t kSumBlock = 2048;

// body(block, begin, end) for the fixed blocks of kSumBlock grains, shared among the threads,
// or as a plain loop on one thread (or inside another parallel region), where an OpenMP region
// would add its fixed cost per call for nothing. For loops that fill several block sums in one
// pass (protocol/fire.hpp), added up in block order as below.
template <class Body>
void for_each_sum_block(std::size_t n, Body&& body) {
  const std::size_t block_count = (n + kSumBlock - 1) / kSumBlock;
  auto run = [&](std::size_t block) {
    body(block, block * kSumBlock, std::min(n, (block + 1) * kSumBlock));
  };
  if (!threads_available()) {
    for (std::size_t block = 0; block < block_count; ++block) run(block);
    return;
  }
#pragma omp parallel for schedule(static)
  for (std::size_t block = 0; block < block_count; ++block) run(block);
}

// Returns sum_{i<n} term(i). `blocks` is scratch space (kept to avoid allocation).
template <class Term>
double deterministic_sum(std::size_t n, Term&& term, std::vector<double>& blocks) {
  const std::size_t block_count = (n + kSumBlock - 1) / kSumBlock;
  blocks.resize(block_count);
  for_each_sum_block(n, [&](std::size_t block, std::size_t begin, std::size_t end) {
    double partial = 0.0;
    for (std::size_t i = begin; i < end; ++i) partial += term(i);
    blocks[block] = partial;
  });
  double total = 0.0;
  for (std::size_t b = 0; b < block_count; ++b) total += blocks[b];
  return total;
}

}  // namespace granrheo
