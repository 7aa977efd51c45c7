#include "starfix/core/work_queue.hpp"

#include <mutex>
#include <thread>

#include "starfix/core/parallel.hpp"

namespace starfix {

namespace {

class ThreadQueue final : public WorkQueue {
 public:
  explicit ThreadQueue(int threads) : threads_(threads) {}

  void run(int n, const Compute& compute, const Collect& collect, const Failed& failed) override {
    std::mutex mutex;
    parallel_for(n, threads_, [&](int worker, int item) {
      std::string result, error;
      try {
        result = compute(worker, item);
      } catch (const std::exception& e) {
        error = e.what();
      }
      std::lock_guard lock(mutex);
      if (error.empty())
        collect(item, std::move(result));
      else
        failed(item, error);
    });
  }
  bool is_root() const override { return true; }
  int processes() const override { return 1; }
  int workers() const override { return worker_count(threads_, 1 << 30); }
  std::string describe() const override { return std::to_string(workers()) + " threads"; }

 private:
  int threads_;
};

}  // namespace

std::unique_ptr<WorkQueue> make_thread_queue(int threads) {
  return std::make_unique<ThreadQueue>(threads);
}

}  // namespace starfix
