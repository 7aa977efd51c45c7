#pragma once
// MPI for the command: a job started by mpirun or srun runs its trials and frames on every process through an
// MPI WorkQueue; started any other way (or built without MPI) the command runs as one process, as ever.
#include <memory>
#include <string>

#include "starfix/core/work_queue.hpp"

namespace starfix::cluster {

// True when this build has MPI (the packages were found and STARFIX_MPI was on).
bool mpi_built();
// What `starfix info` says: the MPI library, or why there is none.
std::string mpi_summary();

// The MPI environment of a process started by a launcher (Open MPI's mpirun, Slurm's srun: OMPI_COMM_WORLD_SIZE,
// PMIX_RANK or PMI_RANK set); MPI_Finalize when it goes out of scope.
class MpiSession {
 public:
  // nullptr when the process was not started by a launcher, or the build has no MPI.
  static std::unique_ptr<MpiSession> start_if_launched(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  const std::string& host() const { return host_; }
  // Items handed out by rank 0 one at a time (a rank that finishes early takes the next), results sent to rank 0.
  // Rank 0 computes too, on a thread of its own while its main thread serves the others: one item at a time per
  // rank (start one rank per core).
  std::unique_ptr<WorkQueue> queue() const;
  // Every rank waits for the others.
  void barrier() const;
  // Ends the job with this exit code on every rank (a rank that failed alone cannot end the others otherwise).
  [[noreturn]] void abort(int code) const;

 private:
  MpiSession(int rank, int size, std::string host) : rank_(rank), size_(size), host_(std::move(host)) {}
  int rank_ = 0, size_ = 1;
  std::string host_;
};

}  // namespace starfix::cluster
