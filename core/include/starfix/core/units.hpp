#pragma once
// Angle units of the project's interfaces (SI radians inside; degrees and arcseconds at the edges). The one
// definition of each: multiply to convert into radians, divide to convert out of them.
#include <numbers>

namespace starfix {

inline constexpr double kDeg = std::numbers::pi / 180.0;  // rad per degree
inline constexpr double kArcsec = kDeg / 3600.0;          // rad per arcsecond

}  // namespace starfix
