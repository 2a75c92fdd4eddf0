// BIF (Bayesian Interchange Format, as read and written by bnlearn, pgmpy and aGrUM).
//
// Supported: `network NAME { property ...; }`, `variable NAME { type discrete [ N ] { v1, v2 };
// property ...; }` and `probability ( X | P1, P2 ) { (p1, p2) x1, x2; table ...; default ...; }`,
// with // and /* */ comments. A `table` entry of a node with parents lists the child's values
// slowest and the parent configurations fastest (pgmpy's reading). Rows must sum to 1 within
// 1e-5; rows off by more than 1e-9 are kept as written and reported as warnings.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "runtime/bn/network.hpp"

namespace coplan::bn {

// A validated network; errors carry file:line:col. Warnings are "file:line:col: text" strings.
Result<Network> read_bif(std::string_view text, std::string_view file_name,
                         std::vector<std::string>* warnings = nullptr);
Result<Network> read_bif_file(const std::string& path,
                              std::vector<std::string>* warnings = nullptr);

// BIF text of the network; count tables are written normalised. Numbers round-trip exactly.
std::string write_bif(const Network& net);

// Shortest text that reads back as exactly `x`.
std::string format_double(double x);

}  // namespace coplan::bn
