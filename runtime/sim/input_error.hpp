// An error in a simulator input file (scene, fault script, human model), prefixed with where in
// the JSON it is ("parts[2].pose: expected 7 numbers").
#pragma once

#include <stdexcept>
#include <string>

namespace coplan::sim {

struct InputError : std::runtime_error {
  InputError(const std::string& where, const std::string& what)
      : std::runtime_error(where + ": " + what) {}
};

}  // namespace coplan::sim
