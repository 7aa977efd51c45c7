// The median of nine values by a fixed selection network (internal to starid): the background mesh's 3 x 3 median
// filter, without nth_element's partitioning of each window, and the same value (a median is a value of the set,
// whichever way it is selected).
#pragma once

#include <algorithm>
#include <array>

namespace starfix::starid::detail {

// Paeth's 19 compare-exchanges (Graphics Gems, "median of 9"): afterwards v[4] is the median. No NaNs.
inline double median_of_9(std::array<double, 9> v) {
  auto sort2 = [&v](int a, int b) {
    const double lo = std::min(v[a], v[b]), hi = std::max(v[a], v[b]);
    v[a] = lo;
    v[b] = hi;
  };
  sort2(1, 2), sort2(4, 5), sort2(7, 8);
  sort2(0, 1), sort2(3, 4), sort2(6, 7);
  sort2(1, 2), sort2(4, 5), sort2(7, 8);
  sort2(0, 3), sort2(5, 8), sort2(4, 7);
  sort2(3, 6), sort2(1, 4), sort2(2, 5);
  sort2(4, 7), sort2(4, 2), sort2(6, 4);
  sort2(4, 2);
  return v[4];
}

}  // namespace starfix::starid::detail
