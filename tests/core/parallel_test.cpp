// The worker pool: every item once, workers within the count, per-worker state, and the first error rethrown.
#include "starfix/core/parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "starfix/core/text_file.hpp"

namespace starfix {
namespace {

TEST(ParallelFor, EveryItemOnceWhateverTheThreadCount) {
  for (int threads : {1, 2, 3, 8}) {
    std::vector<std::atomic<int>> seen(100);
    std::atomic<int> max_worker{-1};
    parallel_for(100, threads, [&](int worker, int item) {
      ++seen[static_cast<std::size_t>(item)];
      int m = max_worker.load();
      while (worker > m && !max_worker.compare_exchange_weak(m, worker)) {
      }
    });
    for (const auto& s : seen) EXPECT_EQ(s.load(), 1);
    EXPECT_LT(max_worker.load(), worker_count(threads, 100));
  }
  EXPECT_EQ(worker_count(8, 3), 3);  // never more threads than items
  EXPECT_EQ(worker_count(2, 100), 2);
  EXPECT_GE(worker_count(0, 100), 1);
}

TEST(ParallelFor, TheFirstErrorIsRethrownAndStopsNewItems) {
  std::atomic<int> started{0};
  EXPECT_THROW(parallel_for(200, 2,
                            [&](int, int item) {
                              ++started;
                              std::this_thread::sleep_for(std::chrono::milliseconds(1));
                              if (item == 5) throw std::runtime_error("item 5");
                            }),
               std::runtime_error);
  EXPECT_LT(started.load(), 50);
  parallel_for(0, 2, [](int, int) { FAIL(); });  // nothing to do
}

TEST(TextFile, WrittenWholeWithNoTemporaryLeft) {
  const auto dir = std::filesystem::temp_directory_path() / "starfix_text_file_test";
  std::filesystem::remove_all(dir);
  const std::string path = (dir / "sub" / "out.csv").string();
  write_text_atomic(path, "a,b\n1,2\n");
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "a,b\n1,2\n");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace starfix
