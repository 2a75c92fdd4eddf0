// Sizes of tables, computed in saturating 64-bit arithmetic and checked against one limit, for
// every reader that builds a conditional probability table: the Bayesian-network engine (BIF,
// model files) and the compiler's checks of task-file networks (docs/bn.md, "Size limits").
#pragma once

#include <cstdint>
#include <string>

namespace coplan {

// Entries (rows × values) of one conditional probability table, and values of one node.
inline constexpr std::uint64_t kMaxTableEntries = std::uint64_t{1} << 24;

// a × b, or UINT64_MAX when the product does not fit.
inline std::uint64_t saturating_multiply(std::uint64_t a, std::uint64_t b) {
  std::uint64_t out = 0;
  if (__builtin_mul_overflow(a, b, &out)) return UINT64_MAX;
  return out;
}

// "16777216 (2^24)" for powers of two, else the number; "more than 2^64" for a saturated size.
inline std::string describe_size(std::uint64_t entries) {
  if (entries == UINT64_MAX) return "more than 2^64";
  std::string out = std::to_string(entries);
  if (entries > 1 && (entries & (entries - 1)) == 0) {
    out += " (2^" + std::to_string(__builtin_ctzll(entries)) + ")";
  }
  return out;
}

// The message for a table of `rows` rows of `values` values over kMaxTableEntries, or "" when
// it fits. Compute `rows` with saturating_multiply.
inline std::string table_size_error(std::string_view node, std::uint64_t rows, std::uint64_t values) {
  const std::uint64_t entries = saturating_multiply(rows, values);
  if (entries <= kMaxTableEntries) return "";
  return "the table of '" + std::string(node) + "' would have " + describe_size(entries) +
         " entries (" + describe_size(rows) + " parent configurations × " +
         std::to_string(values) + " values), over the limit of " + describe_size(kMaxTableEntries) +
         "; give the node fewer parents or fewer values";
}

}  // namespace coplan
