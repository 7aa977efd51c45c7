#pragma once
// The MPI job the command runs in: main() starts it when a launcher (mpirun, srun) started the process. Without
// one (or without MPI in the build) there is no job: one process, its threads, as ever.
#include "starfix/cluster/mpi.hpp"
#include "starfix/core/work_queue.hpp"

namespace starfix::apps {

void set_job(const cluster::MpiSession* session);
const cluster::MpiSession* job();
// The job's queue over its ranks; nullptr without a job (the studies then use their threads).
WorkQueue* job_queue();
// The process that prints, plots and writes: rank 0, or the only process.
bool job_root();

}  // namespace starfix::apps
