#include "runtime/bn/text_input.hpp"

#include <charconv>
#include <cmath>

#include "compiler/support/file_reader.hpp"
#include "runtime/bn/bif.hpp"

namespace coplan::bn {

Result<std::string> read_network_text(const std::string& path) {
  FileReadError failure;
  auto text = read_regular_file(path, kDefaultMaxFileBytes, failure);
  if (!text) {
    Error e = make_error("cannot open file: " + read_error_reason(failure));
    e.file = path;
    return e;
  }
  return std::move(*text);
}

Result<double> parse_probability(std::string_view text) {
  double x = 0;
  const char* end = text.data() + text.size();
  auto [p, ec] = std::from_chars(text.data(), end, x);
  if (text.empty() || ec != std::errc() || p != end)
    return make_error("'" + std::string(text) + "' is not a number");
  if (!std::isfinite(x) || x < 0 || x > 1)
    return make_error("probability " + std::string(text) + " is not in [0, 1]");
  return x;
}

RowSum judge_row_sum(double sum) {
  const double off = std::fabs(sum - 1);
  if (!(off <= kRowSumError)) return RowSum::error;
  return off > kRowSumWarning ? RowSum::warning : RowSum::ok;
}

std::string row_sum_error(std::string_view label, double sum) {
  return std::string(label) + " sums to " + format_double(sum) + ", not 1";
}

std::string row_sum_warning(std::string_view label, double sum) {
  return std::string(label) + " sums to " + format_double(sum) + "; values kept as written";
}

}  // namespace coplan::bn
