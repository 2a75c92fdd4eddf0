// The ranges of the numbers of the language and of the plan graph, and the one conversion of
// seconds to the executor's microseconds. docs/language.md ("Numbers") justifies the bounds:
// every duration of a valid plan, and every sum of them over a valid plan, fits the executor's
// 64-bit microsecond clock with room to spare.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

namespace coplan::ir {

// A duration (task files and plan files): finite, 0 to 1e7 s (about 116 days); the executor
// counts it in whole microseconds (rounded to the nearest).
inline constexpr double kMaxDurationSeconds = 1e7;
// Tries of one operator: a whole number from 1 to 1000.
inline constexpr int kMaxAttempts = 1000;
// A plan's work: the sum over its actions of duration × attempts, the longest a run can take
// when every try of every action runs to its end one after the other.
inline constexpr double kMaxPlanWorkSeconds = 1e12;
// A count of a `counts` table (a Dirichlet pseudo-count).
inline constexpr double kMaxCount = 1e9;

inline constexpr std::int64_t kMicrosPerSecond = 1'000'000;

// Seconds to whole microseconds, rounded to the nearest (halves away from zero); nullopt when
// `seconds` is not finite or its microseconds do not fit an int64.
inline std::optional<std::int64_t> checked_seconds_to_micros(double seconds) {
  if (!std::isfinite(seconds)) return std::nullopt;
  const double us = std::round(seconds * static_cast<double>(kMicrosPerSecond));
  // 2^63 is exactly representable; every double below it converts without overflow.
  constexpr double kLimit = 9223372036854775808.0;
  if (!(us >= -kLimit && us < kLimit)) return std::nullopt;
  return static_cast<std::int64_t>(us);
}

// The same, saturating: NaN gives 0, values beyond the int64 range its nearest end. For numbers
// already validated (durations of a read plan) it is the exact conversion.
inline std::int64_t seconds_to_micros(double seconds) {
  if (std::isnan(seconds)) return 0;
  if (auto us = checked_seconds_to_micros(seconds)) return *us;
  return seconds > 0 ? std::numeric_limits<std::int64_t>::max()
                     : std::numeric_limits<std::int64_t>::min();
}

// Whether `seconds` is a valid duration: finite, 0 to kMaxDurationSeconds.
inline bool valid_duration(double seconds) {
  return seconds >= 0 && seconds <= kMaxDurationSeconds;
}

}  // namespace coplan::ir
