#include "starfix/apps/job.hpp"

#include <memory>

namespace starfix::apps {

namespace {
const cluster::MpiSession* g_session = nullptr;
std::unique_ptr<WorkQueue> g_queue;
}  // namespace

void set_job(const cluster::MpiSession* session) {
  g_session = session;
  g_queue = session ? session->queue() : nullptr;
}
const cluster::MpiSession* job() {
  return g_session;
}
WorkQueue* job_queue() {
  return g_queue.get();
}
bool job_root() {
  return !g_session || g_session->rank() == 0;
}

}  // namespace starfix::apps
