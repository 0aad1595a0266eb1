// The task farm over MPI ranks, as LAMMPS' -partition and GROMACS' multi-simulation run many
// independent simulations in one allocation: rank 0 hands out point indices on request, every
// rank (rank 0 too) runs its points as child processes, so that each point keeps the isolation
// of the local pool. Compiled only where CMake found MPI (GRANRHEO_HAVE_MPI).
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <csignal>
#include <cstdlib>
#include <deque>
#include <map>

#include "cli/signals.hpp"
#include "cli/sweep_farm.hpp"

#ifdef GRANRHEO_HAVE_MPI
#include <mpi.h>
#endif

namespace granrheo::cli {

bool under_mpi_launcher() {
  for (const char* variable : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"}) {
    if (std::getenv(variable) != nullptr) return true;
  }
  return false;
}

#ifndef GRANRHEO_HAVE_MPI

std::optional<int> run_mpi_farm(const SweepContext&, int) {
  if (!under_mpi_launcher()) return std::nullopt;
  fmt::print(
      stderr,
      "granrheo: error: started by an MPI launcher, but this granrheo was built without "
      "MPI (install libopenmpi-dev and rebuild); run the sweep without mpirun, with --jobs\n");
  return 2;
}

#else

namespace {

// Messages: a request for work carries the outcome of the rank's last point in that slot
// {index or -1, exited, code}; the answer is a point index, or -1: no more work.
constexpr int kRequestTag = 1;
constexpr int kAssignTag = 2;
constexpr int kNoPoint = -1;

// Waits for a non-blocking operation without spinning a core (the points need them), and
// without missing a stop signal.
void wait_quietly(MPI_Request& request) {
  int done = 0;
  while (true) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    nap(0.02);
  }
}

struct Slot {
  pid_t pid = -1;
  int index = kNoPoint;
};

// The points a rank runs at once, each a child process; forwards one SIGTERM per child when the
// rank is asked to stop.
class LocalSlots {
 public:
  LocalSlots(const SweepContext& context, int slots) : context_(context), slots_(slots) {}
  int free() const { return slots_ - static_cast<int>(running_.size()); }
  bool empty() const { return running_.empty(); }
  void start(int index) { running_.emplace(start_point(context_, index), index); }
  void forward_stop() {
    if (forwarded_) return;
    for (const auto& [pid, index] : running_) ::kill(pid, SIGTERM);
    forwarded_ = true;
  }
  // The points that ended since the last call, their outcome recorded.
  std::vector<std::pair<int, ExitStatus> > reap(bool stopping) {
    std::vector<std::pair<int, ExitStatus> > ended;
    for (auto it = running_.begin(); it != running_.end();) {
      if (const std::optional<ExitStatus> status = poll_child(it->first)) {
        const bool stopped_here = stopping && (!status->exited || status->code >= 128);
        if (!stopped_here) finish_point(context_, it->second, *status);
        ended.emplace_back(it->second, *status);
        it = running_.erase(it);
      } else {
        ++it;
      }
    }
    return ended;
  }

 private:
  const SweepContext& context_;
  int slots_;
  bool forwarded_ = false;
  std::map<pid_t, int> running_;
};

int rank_zero(const SweepContext& context, int size, int jobs) {
  const std::vector<int> order = points_to_run(context);
  SweepProgress progress(context, order);
  if (!context.quiet) {
    fmt::print(stderr,
               "granrheo: sweep: {} points, {} to run on {} MPI ranks, {} at a time each, {} "
               "thread(s) per point -> {}\n",
               context.sweep.points.size(), order.size(), size, jobs, context.threads,
               context.dir.string());
  }
  std::deque<int> queue(order.begin(), order.end());
  LocalSlots local(context, jobs);
  int remote_slots_open = (size - 1) * jobs;  // slots that will ask again
  int request[3];
  MPI_Request pending_request;
  MPI_Irecv(request, 3, MPI_INT, MPI_ANY_SOURCE, kRequestTag, MPI_COMM_WORLD, &pending_request);
  while (!queue.empty() || !local.empty() || remote_slots_open > 0) {
    const bool stopping = stop_signal().load() != 0;
    if (stopping) {
      queue.clear();
      local.forward_stop();
    }
    bool any = false;
    while (!queue.empty() && local.free() > 0) {
      local.start(queue.front());
      progress.started(queue.front());
      queue.pop_front();
      any = true;
    }
    for (const auto& [index, status] : local.reap(stopping)) {
      progress.finished(index, status, stopping);
      any = true;
    }
    int arrived = 0;
    MPI_Status from;
    MPI_Test(&pending_request, &arrived, &from);
    if (arrived) {
      if (request[0] != kNoPoint) {
        progress.finished(request[0], ExitStatus{request[1] != 0, request[2]}, stopping);
      }
      int answer = kNoPoint;
      if (!queue.empty()) {
        answer = queue.front();
        queue.pop_front();
        progress.started(answer);
      } else {
        --remote_slots_open;
      }
      MPI_Send(&answer, 1, MPI_INT, from.MPI_SOURCE, kAssignTag, MPI_COMM_WORLD);
      MPI_Irecv(request, 3, MPI_INT, MPI_ANY_SOURCE, kRequestTag, MPI_COMM_WORLD, &pending_request);
      any = true;
    }
    if (!any) nap(0.02);
  }
  MPI_Cancel(&pending_request);
  MPI_Request_free(&pending_request);
  return finish_sweep(context, stop_signal().load());
}

void worker(const SweepContext& context, int jobs) {
  LocalSlots local(context, jobs);
  // Per slot: the outcome to report with its next request; a slot told "no more" closes.
  std::vector<std::array<int, 3> > report(static_cast<std::size_t>(jobs), {kNoPoint, 1, 0});
  int open = jobs;
  std::deque<int> idle;
  for (int s = 0; s < jobs; ++s) idle.push_back(s);
  std::map<int, int> slot_of;  // point index -> slot
  while (open > 0 || !local.empty()) {
    const bool stopping = stop_signal().load() != 0;
    if (stopping) local.forward_stop();
    while (!idle.empty()) {
      const int s = idle.front();
      idle.pop_front();
      auto& message = report[static_cast<std::size_t>(s)];
      MPI_Request send;
      MPI_Isend(message.data(), 3, MPI_INT, 0, kRequestTag, MPI_COMM_WORLD, &send);
      wait_quietly(send);
      int answer = kNoPoint;
      MPI_Request receive;
      MPI_Irecv(&answer, 1, MPI_INT, 0, kAssignTag, MPI_COMM_WORLD, &receive);
      wait_quietly(receive);
      if (answer == kNoPoint) {
        --open;
        continue;
      }
      if (stop_signal().load() != 0) {
        // A stop that arrived meanwhile: the point is left for the next run of the sweep, and
        // reported back unstarted with the slot's next request (rank 0 counts it as running).
        report[static_cast<std::size_t>(s)] = {answer, 1, 128 + SIGTERM};
        idle.push_back(s);
        break;
      }
      slot_of[answer] = s;
      local.start(answer);
    }
    bool any = false;
    for (const auto& [index, status] : local.reap(stopping)) {
      const int s = slot_of[index];
      slot_of.erase(index);
      report[static_cast<std::size_t>(s)] = {index, status.exited ? 1 : 0, status.code};
      idle.push_back(s);
      any = true;
    }
    if (!any) nap(0.02);
  }
}

}  // namespace

std::optional<int> run_mpi_farm(const SweepContext& context, int jobs_per_rank) {
  if (!under_mpi_launcher()) return std::nullopt;
  MPI_Init(nullptr, nullptr);
  int rank = 0;
  int size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size == 1) {
    MPI_Finalize();
    return std::nullopt;
  }
  const int jobs = std::max(1, jobs_per_rank);
  // One driver per directory, as for the local pool: rank 0 holds the lock.
  int locked = 1;
  int lock_fd = -1;
  if (rank == 0) {
    const auto lock_path = context.dir / "sweep.lock";
    lock_fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    locked = lock_fd >= 0 && ::flock(lock_fd, LOCK_EX | LOCK_NB) == 0 ? 1 : 0;
    if (!locked) {
      fmt::print(stderr, "granrheo: error: --out: another granrheo sweep is running in {}\n",
                 context.dir.string());
    }
  }
  MPI_Bcast(&locked, 1, MPI_INT, 0, MPI_COMM_WORLD);
  int code = 2;
  if (locked) {
    if (rank == 0) {
      code = rank_zero(context, size, jobs);
    } else {
      worker(context, jobs);
    }
  }
  // Every rank leaves with rank 0's exit code, after a barrier that does not spin.
  MPI_Request barrier;
  MPI_Ibarrier(MPI_COMM_WORLD, &barrier);
  wait_quietly(barrier);
  MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (lock_fd >= 0) ::close(lock_fd);
  MPI_Finalize();
  return code;
}

#endif

}  // namespace granrheo::cli
