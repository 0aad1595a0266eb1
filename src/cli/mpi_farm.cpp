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

// Messages. A rank asks for work per free slot, with the outcome of the slot's last point
// {index or -1, exited, code, flags}; flags: kClosing (the rank is stopping: answer -1 and
// close the slot), kUnstarted (the index comes back unrun, to be handed out again). The answer
// is a point index, or -1: no more work for that slot. Rank 0 tells every rank to stop with one
// kStopTag message when it is asked to stop itself.
constexpr int kRequestTag = 1;
constexpr int kAssignTag = 2;
constexpr int kStopTag = 3;
constexpr int kNoPoint = -1;
constexpr int kClosing = 1;
constexpr int kUnstarted = 2;
using Request = std::array<int, 4>;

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

// The points a rank runs at once, each a child process; passes the stop on once per child when
// the rank is asked to stop.
class LocalSlots {
 public:
  LocalSlots(const SweepContext& context, int slots) : context_(context), slots_(slots) {}
  int free() const { return slots_ - static_cast<int>(running_.size()); }
  bool empty() const { return running_.empty(); }
  // False when the process could not be started (said on stderr and recorded); the rank then
  // starts no more, rather than fail every point left at once.
  bool start(int index) {
    if (!start_recorded(context_, index, running_)) broken_ = true;
    return !broken_;
  }
  bool broken() const { return broken_; }
  void forward_stop() {
    if (forwarded_) return;
    for (const auto& [pid, index] : running_) ::kill(pid, kForwardedStop);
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
  bool broken_ = false;
  std::map<pid_t, int> running_;
};

int rank_zero(const SweepContext& context, int size, int jobs, bool& sent_stop) {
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
  bool told_to_stop = false;
  // Sent and left to complete on its own (a rank takes it in its loop, or after the final
  // barrier): the buffer outlives the call.
  static int stop_payload = 0;
  Request request{};
  MPI_Request pending_request;
  MPI_Irecv(request.data(), 4, MPI_INT, MPI_ANY_SOURCE, kRequestTag, MPI_COMM_WORLD,
            &pending_request);
  // Until every point has run or is given up: a queue that no slot can take (this rank cannot
  // start processes and every other rank's slots have closed) is left for the next run.
  while (!local.empty() || remote_slots_open > 0 || (!queue.empty() && !local.broken())) {
    const bool stopping = stop_signal().load() != 0;
    if (stopping && !told_to_stop) {
      queue.clear();
      local.forward_stop();
      for (int rank = 1; rank < size; ++rank) {
        MPI_Request message;
        MPI_Isend(&stop_payload, 1, MPI_INT, rank, kStopTag, MPI_COMM_WORLD, &message);
        MPI_Request_free(&message);
      }
      told_to_stop = true;
      sent_stop = true;
    }
    bool any = false;
    while (!queue.empty() && local.free() > 0 && !local.broken()) {
      const int index = queue.front();
      queue.pop_front();
      progress.started(index);
      if (!local.start(index)) progress.finished(index, ExitStatus{true, 1}, false);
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
      const bool closing = (request[3] & kClosing) != 0;
      if (request[0] != kNoPoint) {
        if ((request[3] & kUnstarted) != 0) {
          progress.returned(request[0]);
          if (!stopping) queue.push_front(request[0]);
        } else {
          progress.finished(request[0], ExitStatus{request[1] != 0, request[2]},
                            stopping || closing);
        }
      }
      int answer = kNoPoint;
      if (!closing && !stopping && !queue.empty()) {
        answer = queue.front();
        queue.pop_front();
        progress.started(answer);
      } else {
        --remote_slots_open;
      }
      MPI_Send(&answer, 1, MPI_INT, from.MPI_SOURCE, kAssignTag, MPI_COMM_WORLD);
      MPI_Irecv(request.data(), 4, MPI_INT, MPI_ANY_SOURCE, kRequestTag, MPI_COMM_WORLD,
                &pending_request);
      any = true;
    }
    if (!any) nap(0.02);
  }
  MPI_Cancel(&pending_request);
  MPI_Request_free(&pending_request);
  return finish_sweep(context, stop_signal().load());
}

// Returns whether rank 0's stop message was taken.
bool worker(const SweepContext& context, int jobs) {
  LocalSlots local(context, jobs);
  // Per slot: what to report with its next request.
  std::vector<Request> report(static_cast<std::size_t>(jobs), Request{kNoPoint, 1, 0, 0});
  int open = jobs;
  std::deque<int> idle;
  for (int s = 0; s < jobs; ++s) idle.push_back(s);
  std::map<int, int> slot_of;  // point index -> slot
  bool told_to_stop = false;
  while (open > 0 || !local.empty()) {
    if (!told_to_stop) {
      int waiting = 0;
      MPI_Iprobe(0, kStopTag, MPI_COMM_WORLD, &waiting, MPI_STATUS_IGNORE);
      if (waiting) {
        int payload = 0;
        MPI_Recv(&payload, 1, MPI_INT, 0, kStopTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        told_to_stop = true;
      }
    }
    const bool stopping = told_to_stop || stop_signal().load() != 0;
    if (stopping) local.forward_stop();
    while (!idle.empty()) {
      const int s = idle.front();
      idle.pop_front();
      Request message = report[static_cast<std::size_t>(s)];
      if (stopping || local.broken()) message[3] |= kClosing;
      MPI_Request send;
      MPI_Isend(message.data(), 4, MPI_INT, 0, kRequestTag, MPI_COMM_WORLD, &send);
      wait_quietly(send);
      int answer = kNoPoint;
      MPI_Request receive;
      MPI_Irecv(&answer, 1, MPI_INT, 0, kAssignTag, MPI_COMM_WORLD, &receive);
      wait_quietly(receive);
      if (answer == kNoPoint) {
        --open;
        continue;
      }
      if (told_to_stop || stop_signal().load() != 0) {
        // A stop that arrived meanwhile: the point goes back unrun with the slot's next request,
        // which also closes the slot.
        report[static_cast<std::size_t>(s)] = {answer, 1, 0, kUnstarted};
        idle.push_back(s);
        break;
      }
      if (!local.start(answer)) {
        // This rank cannot start processes: the point is reported failed and the slot closes
        // with it; the other ranks take the rest.
        report[static_cast<std::size_t>(s)] = {answer, 1, 1, kClosing};
        idle.push_back(s);
        break;
      }
      slot_of[answer] = s;
    }
    bool any = false;
    for (const auto& [index, status] : local.reap(stopping)) {
      const int s = slot_of[index];
      slot_of.erase(index);
      report[static_cast<std::size_t>(s)] = {index, status.exited ? 1 : 0, status.code, 0};
      idle.push_back(s);
      any = true;
    }
    if (!any) nap(0.02);
  }
  return told_to_stop;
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
  bool sent_stop = false;
  bool took_stop = false;
  if (locked) {
    if (rank == 0) {
      code = rank_zero(context, size, jobs, sent_stop);
    } else {
      took_stop = worker(context, jobs);
    }
  }
  // After a barrier that does not spin, rank 0 leaves with the sweep's exit code and the other
  // ranks with 0, so that mpirun's exit code is rank 0's (a refused lock: 2 from every rank).
  MPI_Request barrier;
  MPI_Ibarrier(MPI_COMM_WORLD, &barrier);
  wait_quietly(barrier);
  // A rank whose slots had closed before rank 0's stop message came takes it now, so that no
  // message is left unreceived at MPI_Finalize.
  int stop_sent = sent_stop ? 1 : 0;
  MPI_Bcast(&stop_sent, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (rank != 0 && stop_sent != 0 && !took_stop) {
    int payload = 0;
    MPI_Recv(&payload, 1, MPI_INT, 0, kStopTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  }
  if (lock_fd >= 0) ::close(lock_fd);
  MPI_Finalize();
  return rank == 0 || !locked ? code : 0;
}

#endif

}  // namespace granrheo::cli
