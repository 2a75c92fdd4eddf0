// What the network readers (BIF, UAI, CSV learning) share: reading a whole file, parsing one
// probability and judging the sum of one table row. Messages carry no position; each reader
// places them at its own token.
#pragma once

#include <string>
#include <string_view>

#include "runtime/bn/result.hpp"

namespace coplan::bn {

// Rows of a table read from a file must sum to 1 within this (files written with 5–6 decimals);
// beyond kRowSumWarning they are kept as written and reported as a warning.
inline constexpr double kRowSumError = 1e-5;
inline constexpr double kRowSumWarning = 1e-9;

// The text of the regular file at `path` (bounded by the support library's size limit); the
// error names the file and the reason ("cannot open file: no such file").
Result<std::string> read_network_text(const std::string& path);

// `text` as a probability: the whole word is a decimal number, finite, within [0, 1]. The error
// is "'abc' is not a number" or "probability 1.5 is not in [0, 1]".
Result<double> parse_probability(std::string_view text);

enum class RowSum { ok, warning, error };
RowSum judge_row_sum(double sum);

// "LABEL sums to S, not 1" and "LABEL sums to S; values kept as written".
std::string row_sum_error(std::string_view label, double sum);
std::string row_sum_warning(std::string_view label, double sum);

}  // namespace coplan::bn
