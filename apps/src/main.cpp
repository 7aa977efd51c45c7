#include <cstdio>
#include <iostream>
#include <sstream>

#include "starfix/apps/io_util.hpp"
#include "starfix/apps/job.hpp"
#include "starfix/apps/run_cli.hpp"
#include "starfix/cluster/mpi.hpp"

int main(int argc, char** argv) {
  starfix::apps::keep_freed_memory();
  const auto session = starfix::cluster::MpiSession::start_if_launched(argc, argv);
  starfix::apps::set_job(session.get());
  // Rank 0 speaks for the job; the others keep their output and show it only if they fail.
  std::ostringstream quiet;
  std::streambuf* const out = std::cout.rdbuf();
  std::streambuf* const err = std::cerr.rdbuf();
  if (!starfix::apps::job_root()) {
    std::cout.rdbuf(quiet.rdbuf());
    std::cerr.rdbuf(quiet.rdbuf());
  }
  const int rc = starfix::apps::run_cli(argc, argv);
  std::cout.rdbuf(out);  // before `quiet` goes: the streams are flushed at exit
  std::cerr.rdbuf(err);
  if (session && session->size() > 1 && rc != 0) {
    if (session->rank() != 0)
      std::fprintf(stderr, "starfix rank %d (%s):\n%s", session->rank(), session->host().c_str(), quiet.str().c_str());
    std::fflush(stderr);
    session->abort(rc);  // the others may be waiting for this rank: end the job
  }
  return rc;
}
