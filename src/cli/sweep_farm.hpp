// What the ways of running a sweep's points share (cli/sweep_command.cpp): the local pool of
// processes and the task farm over MPI ranks start each point as its own process, record its
// outcome in the sweep's directory, and report the sweep's progress alike.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cli/child_process.hpp"
#include "sweep/results.hpp"
#include "sweep/sweep_file.hpp"

namespace granrheo::cli {

// `--point I` of a point whose run another process holds (a retried or requeued job beside the
// first): neither done nor failed, and nothing is recorded (EX_TEMPFAIL).
inline constexpr int kRunningElsewhere = 75;

// The signal a sweep passes on to its points, and a point gets when its sweep process dies:
// stop with a checkpoint, and never a second, killing request (cli/signals.hpp).
inline constexpr int kForwardedStop = SIGUSR1;

struct SweepContext {
  sweep::Sweep sweep;
  std::filesystem::path dir;
  // Where the prepared packings are kept (DIR/packings, or --packings: one store that several
  // sweeps of the same systems share).
  std::filesystem::path packings;
  std::string sweep_path;
  int threads = 1;
  bool quiet = false;
};

// The points not done yet, longest first (grain-steps: the period 2 pi / omega, the strain and
// the size set a point's length), ties in index order.
std::vector<int> points_to_run(const SweepContext& context);

// `granrheo sweep FILE --out DIR --point I`: point I as its own process, its output appended to
// DIR/logs/NAME.log.
std::vector<std::string> point_command(const SweepContext& context, int index);
pid_t start_point(const SweepContext& context, int index);

// start_point into `running`; false (said on stderr, and recorded as the point's failure) when
// the process cannot be started.
bool start_recorded(const SweepContext& context, int index, std::map<pid_t, int>& running);

// Records why a point's process failed (its exit code, or the signal that killed it, and the
// last error line of its log); nothing for a success.
void finish_point(const SweepContext& context, int index, const ExitStatus& status);

// Points done / running / failed, and an ETA from the grain-steps done so far, one line on
// stderr per finished point.
class SweepProgress {
 public:
  SweepProgress(const SweepContext& context, const std::vector<int>& order);
  void started(int index);
  // `stopping`: the sweep was asked to stop, and a point that ended unfinished is not a failure.
  void finished(int index, const ExitStatus& status, bool stopping);
  // A point handed out but given back unstarted (its rank was stopping).
  void returned(int index);

 private:
  const SweepContext& context_;
  std::chrono::steady_clock::time_point start_;
  int total_ = 0;
  int done_ = 0;
  int running_ = 0;
  int failed_ = 0;
  double remaining_cost_ = 0.0;
  double finished_cost_ = 0.0;
};

// sweep::collect under the directory's lock, so that a collect beside a running sweep does not
// write the tables at the same time.
sweep::Collected collect_tables(const std::filesystem::path& dir);

// Collects the tables and returns the sweep's exit code: 0 all done, 1 some failed (named) or
// unfinished, 128 + signal when stopped.
int finish_sweep(const SweepContext& context, int stopped_by);

// Whether this process was started by an MPI launcher (mpirun, srun with PMIx).
bool under_mpi_launcher();

// Under an MPI launcher with more than one rank: rank 0 hands the points out one by one to every
// rank (itself included), each running `jobs_per_rank` points at a time as child processes, and
// returns the sweep's exit code on every rank. nullopt when not under MPI or with one rank (the
// local pool then runs the sweep). A build without MPI refuses to run under a launcher.
std::optional<int> run_mpi_farm(const SweepContext& context, int jobs_per_rank);

}  // namespace granrheo::cli
