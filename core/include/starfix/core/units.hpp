#pragma once
// Angle units of the project's interfaces (SI radians inside; degrees and arcseconds at the edges). The one
// definition of each: multiply to convert into radians, divide to convert out of them.
#include <numbers>

namespace starfix {

inline constexpr double kDeg = std::numbers::pi / 180.0;  // rad per degree
inline constexpr double kArcsec = kDeg / 3600.0;          // rad per arcsecond
// The reciprocals, where a value is converted out of radians by multiplication.
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;
inline constexpr double kArcsecPerRad = 180.0 * 3600.0 / std::numbers::pi;
// Proper motions and parallaxes.
inline constexpr double kMasToRad = std::numbers::pi / (180.0 * 3600.0 * 1000.0);

}  // namespace starfix
