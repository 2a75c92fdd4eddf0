#include "tools/coplan/network_input.hpp"

#include <fstream>
#include <iostream>
#include <vector>

#include "compiler/support/file_reader.hpp"
#include "runtime/bn/loader.hpp"
#include "runtime/bn/model_file.hpp"
#include "tools/coplan/command.hpp"

namespace coplan::cli {

std::optional<bn::Network> load_network_input(std::string_view command, const NetworkInput& in,
                                              int& exit_code) {
  for (const std::string& path : {in.file, in.model}) {
    FileReadError failure;
    if (!path.empty() && !check_regular_file(path, failure)) {
      std::cerr << "coplan " << command << ": cannot read " << path << ": "
                << read_error_reason(failure) << "\n";
      exit_code = kExitUsage;
      return std::nullopt;
    }
  }
  std::vector<std::string> warnings;
  auto net = bn::load_network(in.file, in.bn, warnings);
  for (const std::string& w : warnings) std::cerr << "warning: " << w << "\n";
  if (!net) {
    std::cerr << net.error().describe() << "\n";
    exit_code = kExitErrors;
    return std::nullopt;
  }
  if (!in.model.empty()) {
    if (auto s = bn::load_model(*net, in.model); !s) {
      std::cerr << s.error().describe() << "\n";
      exit_code = kExitErrors;
      return std::nullopt;
    }
  }
  return std::move(*net);
}

}  // namespace coplan::cli
