#pragma once
// Where independent items (Monte Carlo trials, frames) run: the threads of this process, or every process of an MPI
// job (cluster/mpi_queue.hpp). Items are handed out in index order from one queue (a worker that finishes early
// takes the next), results travel as bytes to the root process, which collects them. Results that depend on the
// item index only therefore never depend on the layout: callers fold them in index order.
#include <functional>
#include <memory>
#include <string>

namespace starfix {

class WorkQueue {
 public:
  virtual ~WorkQueue() = default;

  using Compute = std::function<std::string(int worker, int item)>;
  using Collect = std::function<void(int item, std::string result)>;
  using Failed = std::function<void(int item, const std::string& message)>;

  // Every process of the job calls run with the same n. compute(worker, i) runs once for each i in [0, n) on some
  // process (worker in [0, workers()) for per-thread state); on the root, collect(i, result) receives each result,
  // one call at a time, in completion order. An item whose compute throws goes to failed(i, message) on the root
  // instead (the message names where it ran) and the others go on. Returns on every process once all items are done.
  virtual void run(int n, const Compute& compute, const Collect& collect, const Failed& failed) = 0;

  virtual bool is_root() const = 0;   // the process that collects, prints and writes
  virtual int processes() const = 0;  // 1 without MPI
  virtual int workers() const = 0;    // compute threads of this process
  virtual std::string describe() const = 0;
  // What the root gathered so far (results, bytes, seconds spent taking them in), for the scaling figures; empty
  // where nothing travels.
  virtual std::string stats() const { return {}; }
};

// This process's threads (0: all cores), collecting on the calling thread's process.
std::unique_ptr<WorkQueue> make_thread_queue(int threads);

}  // namespace starfix
