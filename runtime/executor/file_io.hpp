// Whole-file input and output for the runtime and the command line: one reader whose errors
// name the file, and an atomic writer for plans, traces and exports.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace coplan::exec {

// The file's bytes, or nullopt with `error` set to "PATH: cannot read".
std::optional<std::string> read_text_file(const std::string& path, std::string& error);

// Writes `data` to `path` atomically (temp file + fsync + rename). "" or an error message.
std::string write_file_atomic(const std::string& path, std::string_view data);

}  // namespace coplan::exec
