// The build without MPI: no launcher is ever recognised, the command runs as one process.
#include <cstdlib>

#include "starfix/cluster/mpi.hpp"

namespace starfix::cluster {

bool mpi_built() {
  return false;
}
std::string mpi_summary() {
  return "not built (no MPI packages found, or -DSTARFIX_MPI=OFF): runs on one machine";
}
std::unique_ptr<MpiSession> MpiSession::start_if_launched(int&, char**&) {
  return nullptr;
}
MpiSession::~MpiSession() = default;
std::unique_ptr<WorkQueue> MpiSession::queue() const {
  return make_thread_queue(1);
}
void MpiSession::barrier() const {}
void MpiSession::abort(int code) const {
  std::exit(code);
}

}  // namespace starfix::cluster
