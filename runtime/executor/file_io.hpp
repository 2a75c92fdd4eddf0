// The runtime's names for the project's file reader and atomic writer
// (compiler/support/file_io.hpp, rules in docs/runtime.md, "Files").
#pragma once

#include "compiler/support/file_io.hpp"

namespace coplan::exec {

using coplan::read_text_file;
using coplan::write_file_atomic;

}  // namespace coplan::exec
