// Whole-file input and output for every layer (compiler, runtime, command line): one reader
// whose errors name the file, and the one atomic writer for everything the tools write
// (formatted task files, plan graphs, traces, learned models, exports). The rules are in
// docs/runtime.md, "Files".
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace coplan {

// The file's bytes, or nullopt with `error` set to "PATH: cannot read".
std::optional<std::string> read_text_file(const std::string& path, std::string& error);

// Replaces the contents of `path` with `data` so that a reader (or a crash at any moment) sees
// either the old file or the new one, never a part:
//  - a symbolic link is followed (through chains of them) and the file it points to is
//    replaced; the link itself stays;
//  - the data goes to a temporary `.NAME.tmp.PID.N` in the target's directory, created with
//    mode 0666 minus the umask, which is fsync'ed, given the existing file's mode (and owner,
//    where permitted), renamed over the target, and the directory is fsync'ed;
//  - a target that exists but is not a regular file (a pipe, /dev/stdout) is written in place;
//  - on every failure the temporary is removed and the target is left as it was.
// After a successful write, temporaries of the same target left by processes that no longer
// exist (killed while writing) are removed. Returns "" or an error naming the path, the step
// that failed and strerror: "cannot write out/plan.json: cannot create a temporary file in
// out: Permission denied".
std::string write_file_atomic(const std::string& path, std::string_view data);

// Removes the temporaries of `path` (as write_file_atomic names them, in the directory of the
// file a symbolic link `path` points to) whose writing process no longer exists on this
// machine. Returns how many were removed.
std::size_t remove_stale_temporaries(const std::string& path);

}  // namespace coplan
