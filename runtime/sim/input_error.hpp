// An error in a simulator input file (scene, fault script, human model), prefixed with where in
// the JSON it is ("parts[2].pose: expected 7 numbers"). It is the one input-error type of every
// checked JSON input (runtime/backends/json_input.hpp), so all of them are reported the same way:
// "FILE:LINE:COL: LOCATION: PROBLEM".
#pragma once

#include "runtime/backends/json_input.hpp"

namespace coplan::sim {

using backends::InputError;

}  // namespace coplan::sim
