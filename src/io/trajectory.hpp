// trajectory.xyz: snapshots of the grains in extended XYZ (the OVITO / ASE convention), one
// frame per protocol::Frame (output.trajectory_every). Each frame is
//
//   N
//   Lattice="ax ay az bx by bz cx cy cz" Properties=species:S:1:pos:R:3:radius:R:1:id:I:1
//     Time=t Step=n Strain=gamma pbc="T T T"                      (one line)
//   G x y z radius id                                             (N lines)
//
// The cell is the sheared Lees-Edwards parallelepiped a = (L_x, 0, 0), b = (tilt L_y, L_y, 0),
// c = (0, 0, L_z); the positions lie inside it (fractional coordinates in [0, 1), up to the
// rounding to 10 significant digits). In 2D, z = 0, c = (0, 0, 1) and pbc="T T F". `id` is the
// grain's creation index, constant across frames. Every frame is flushed as it is written.
#pragma once

#include <cstdio>
#include <string>

#include "protocol/shear_run.hpp"

namespace granrheo::io {

inline constexpr const char* kTrajectoryProperties = "species:S:1:pos:R:3:radius:R:1:id:I:1";

class TrajectoryWriter {
 public:
  explicit TrajectoryWriter(const std::string& path);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  // Appends one frame and flushes it.
  void write(const protocol::Frame& frame);

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
};

// The nine numbers of the Lattice="..." value (cell vectors a, b, c), space separated.
std::string lattice_string(const protocol::Frame& frame);

// One whole frame as written by TrajectoryWriter: N + 2 lines, each ending in a newline.
std::string format_frame(const protocol::Frame& frame);

}  // namespace granrheo::io
