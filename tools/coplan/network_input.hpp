// Loading the network a `coplan bn` or `coplan train` command works on: a .task, .bif or model
// file, the network chosen with --bn, and an optional model file overlaid on its tables.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "runtime/bn/network.hpp"

namespace coplan::cli {

struct NetworkInput {
  std::string file;   // the network file
  std::string bn;     // --bn NAME: which network of the file; empty when it has one
  std::string model;  // --model FILE: tables to load over the file's; may be empty
};

// Prints errors as "coplan COMMAND: ..." and sets `exit_code` (2 unreadable, 1 invalid) when it
// returns nothing.
std::optional<bn::Network> load_network_input(std::string_view command, const NetworkInput& in,
                                              int& exit_code);

}  // namespace coplan::cli
