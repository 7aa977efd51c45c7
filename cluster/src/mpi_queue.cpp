// The MPI job: session start and end, and the work queue that spreads items over the ranks.
#include <mpi.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "starfix/cluster/mpi.hpp"

namespace starfix::cluster {

namespace {

constexpr int kTagRequest = 11;  // worker -> rank 0: [int32 item or -1][uint8 ok][result bytes or error text]
constexpr int kTagReply = 12;    // rank 0 -> worker: int32 next item, -1 when none is left

void check(int status, const char* what) {
  if (status != MPI_SUCCESS) throw std::runtime_error(std::string("MPI ") + what + " failed");
}

std::string request(int item, bool ok, const std::string& payload) {
  std::string m(sizeof(std::int32_t) + 1, '\0');
  const auto i = static_cast<std::int32_t>(item);
  std::memcpy(m.data(), &i, sizeof i);
  m[sizeof i] = ok ? 1 : 0;
  return m + payload;
}

class MpiQueue final : public WorkQueue {
 public:
  MpiQueue(int rank, int size, std::string host) : rank_(rank), size_(size), host_(std::move(host)) {}

  void run(int n, const Compute& compute, const Collect& collect, const Failed& failed) override {
    if (rank_ == 0)
      serve(n, compute, collect, failed);
    else
      work(compute);
    quiet_barrier();  // a rank told "none left" returns only once every item of the run is in
  }
  bool is_root() const override { return rank_ == 0; }
  int processes() const override { return size_; }
  int workers() const override { return 1; }
  std::string describe() const override { return std::to_string(size_) + " MPI ranks"; }
  std::string stats() const override {
    if (rank_ != 0 || results_ == 0) return {};
    char line[200];
    std::snprintf(line, sizeof line,
                  "MPI: %d ranks; %ld results gathered on rank 0, %.1f kB each on average, %.3f s taking them in "
                  "(decoding and folding)",
                  size_, results_, 1e-3 * static_cast<double>(bytes_) / static_cast<double>(results_), collect_s_);
    return line;
  }

 private:
  // MPI_Barrier spins a core while it waits, which slows the ranks still computing on the same machine.
  static void quiet_barrier() {
    MPI_Request r;
    check(MPI_Ibarrier(MPI_COMM_WORLD, &r), "barrier");
    for (int done = 0;;) {
      check(MPI_Test(&r, &done, MPI_STATUS_IGNORE), "barrier");
      if (done) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  std::string where() const { return "rank " + std::to_string(rank_) + " (" + host_ + ")"; }

  // A worker rank: ask for an item, compute it, send it back with the next request, until none is left.
  void work(const Compute& compute) {
    std::string message = request(-1, true, "");
    for (;;) {
      check(MPI_Send(message.data(), static_cast<int>(message.size()), MPI_BYTE, 0, kTagRequest, MPI_COMM_WORLD),
            "send");
      std::int32_t item = -1;
      check(MPI_Recv(&item, 1, MPI_INT32_T, 0, kTagReply, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "receive");
      if (item < 0) return;
      try {
        message = request(item, true, compute(0, item));
      } catch (const std::exception& e) {
        message = request(item, false, where() + ": " + e.what());
      }
    }
  }

  // Rank 0: its main thread hands out items and takes in results (the only thread that calls MPI); a second thread
  // computes items from the same counter.
  void serve(int n, const Compute& compute, const Collect& collect, const Failed& failed) {
    std::atomic<int> next{0};
    std::mutex mutex;
    struct Local {
      int item;
      bool ok;
      std::string payload;
    };
    std::deque<Local> local;
    std::atomic<bool> computing{true};
    std::thread own([&] {
      for (int i = next++; i < n; i = next++) {
        Local r{i, true, {}};
        try {
          r.payload = compute(0, i);
        } catch (const std::exception& e) {
          r.ok = false;
          r.payload = where() + ": " + e.what();
        }
        std::lock_guard lock(mutex);
        local.push_back(std::move(r));
      }
      computing = false;
    });
    auto hand_in = [&](int item, bool ok, std::string payload) {
      const auto t0 = std::chrono::steady_clock::now();
      ++results_;
      bytes_ += payload.size();
      if (ok)
        collect(item, std::move(payload));
      else
        failed(item, payload);
      collect_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    int active = size_ - 1;
    std::vector<char> buffer;
    try {
      while (active > 0 || computing || !local.empty()) {
        bool busy = false;
        for (;;) {  // rank 0's own results
          std::unique_lock lock(mutex);
          if (local.empty()) break;
          Local r = std::move(local.front());
          local.pop_front();
          lock.unlock();
          hand_in(r.item, r.ok, std::move(r.payload));
          busy = true;
        }
        int flag = 0;
        MPI_Status status;
        check(MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &flag, &status), "probe");
        if (flag) {
          int count = 0;
          MPI_Get_count(&status, MPI_BYTE, &count);
          buffer.resize(static_cast<std::size_t>(count));
          check(MPI_Recv(buffer.data(), count, MPI_BYTE, status.MPI_SOURCE, kTagRequest, MPI_COMM_WORLD,
                         MPI_STATUS_IGNORE),
                "receive");
          std::int32_t item = -1;
          std::memcpy(&item, buffer.data(), sizeof item);
          if (item >= 0)
            hand_in(item, buffer[sizeof item] != 0,
                    std::string(buffer.data() + sizeof item + 1, buffer.size() - sizeof item - 1));
          int give = next++;
          std::int32_t reply = give < n ? give : -1;
          check(MPI_Send(&reply, 1, MPI_INT32_T, status.MPI_SOURCE, kTagReply, MPI_COMM_WORLD), "send");
          if (reply < 0) --active;
          busy = true;
        }
        if (!busy) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // no busy polling of a core
      }
    } catch (...) {
      next = n;
      own.join();
      throw;
    }
    own.join();
  }

  int rank_, size_;
  std::string host_;
  long results_ = 0;
  std::size_t bytes_ = 0;
  double collect_s_ = 0.0;
};

}  // namespace

bool mpi_built() {
  return true;
}

std::string mpi_summary() {
  char version[MPI_MAX_LIBRARY_VERSION_STRING];
  int length = 0;
  MPI_Get_library_version(version, &length);
  std::string v(version, static_cast<std::size_t>(length));
  if (const auto cut = v.find_first_of(",\n"); cut != std::string::npos) v = v.substr(0, cut);
  return "built with " + v + " (mpirun -n N starfix nav|e2e ...)";
}

std::unique_ptr<MpiSession> MpiSession::start_if_launched(int& argc, char**& argv) {
  const bool launched = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK") || std::getenv("PMI_RANK");
  if (!launched) return nullptr;
  int provided = 0;
  check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "init");
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  char host[256] = "";
  gethostname(host, sizeof host - 1);
  return std::unique_ptr<MpiSession>(new MpiSession(rank, size, host));
}

MpiSession::~MpiSession() {
  MPI_Finalize();
}

std::unique_ptr<WorkQueue> MpiSession::queue() const {
  return std::make_unique<MpiQueue>(rank_, size_, host_);
}

void MpiSession::barrier() const {
  MPI_Request r;
  check(MPI_Ibarrier(MPI_COMM_WORLD, &r), "barrier");
  for (int done = 0; !done;) {
    check(MPI_Test(&r, &done, MPI_STATUS_IGNORE), "barrier");
    if (!done) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void MpiSession::abort(int code) const {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::abort();
}

}  // namespace starfix::cluster
