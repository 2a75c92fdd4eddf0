// Model files: a network's learned tables as JSON (schema in docs/bn-model-file.md).
#pragma once

#include <string>

#include "runtime/bn/network.hpp"

namespace coplan::bn {

inline constexpr int kModelFormatVersion = 1;

std::string model_to_json(const Network& net);
// Writes atomically: a temporary file in the same directory, fsync, rename, fsync of the directory.
Status save_model(const Network& net, const std::string& path);
// Overlays the tables in the JSON onto `net`. The file must name the same network, and every node
// it lists must exist with the same values, parents and row count; nodes it omits keep their
// tables. On any error `net` is left unchanged.
Status overlay_model(Network& net, std::string_view json,
                     std::string_view file_name = "model.json");
Status load_model(Network& net, const std::string& path);
// A whole network from a model file alone: the entries' values and parents give the structure,
// then their tables. For a network whose declaration is not at hand (a plan file's networks).
Result<Network> network_from_model(std::string_view json,
                                   std::string_view file_name = "model.json");
Result<Network> load_network_from_model(const std::string& path);

}  // namespace coplan::bn
