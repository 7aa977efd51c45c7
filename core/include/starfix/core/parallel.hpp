#pragma once
// The one worker pool of the project: the Monte Carlo trials of `nav` and the image trials of `e2e` run through it.
// Items are handed out in index order from a shared counter (a worker that finishes early takes the next), so
// results that depend only on the item index do not depend on the thread count or the order of completion.
#include <functional>

namespace starfix {

// Runs work(worker, item) for every item in [0, count) on `threads` threads (0: the hardware concurrency; never
// more threads than items). `worker` in [0, threads) lets a caller keep per-thread state (a GL context, scratch
// images). After the first exception no new item starts; it is rethrown once all threads have stopped.
void parallel_for(int count, int threads, const std::function<void(int worker, int item)>& work);

// The thread count parallel_for uses for `threads` (0: all cores) and `count` items.
int worker_count(int threads, int count);

}  // namespace starfix
