// Whether a parallel region opened here would get more than one thread: false on one thread
// and inside a region that already uses the levels allowed (an ensemble's sample), where a
// region would run as a team of one. Loops then run without a region, which has a fixed cost
// per call even for a team of one (docs/performance.md).
#pragma once

#include <omp.h>

namespace granrheo {

inline bool threads_available() {
  return omp_get_max_threads() > 1 && omp_get_active_level() < omp_get_max_active_levels();
}

}  // namespace granrheo
