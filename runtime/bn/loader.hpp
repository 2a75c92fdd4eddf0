// Network loaders by file extension, so that front ends (task files, BIF, ...) can supply networks
// without this library depending on them. ".bif" and ".uai" are built in.
#pragma once

#include <string>
#include <vector>

#include "runtime/bn/network.hpp"

namespace coplan::bn {

// Loads network `name` (empty: the file's only or first network) from `path`; appends warnings.
using NetworkLoader = Result<Network> (*)(const std::string& path, const std::string& name,
                                          std::vector<std::string>& warnings);

// Registers (or replaces) the loader for an extension such as ".task".
void register_network_loader(const std::string& extension, NetworkLoader loader);
// Dispatches on the extension of `path`; a validated network or a clear error.
Result<Network> load_network(const std::string& path, const std::string& name,
                             std::vector<std::string>& warnings);

}  // namespace coplan::bn
