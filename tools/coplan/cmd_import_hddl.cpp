// `coplan import-hddl`: translates an HDDL domain and problem into a Coplan task file.
#include <iostream>

#include "compiler/driver/frontend.hpp"
#include "compiler/support/file_io.hpp"
#include "tools/coplan/hddl_input.hpp"

namespace coplan::cli {

namespace {

constexpr std::string_view kUsage = "coplan import-hddl DOMAIN.hddl PROBLEM.hddl [-o OUT.task]";

int run_import_hddl(Args args);
const Command kImport{"import-hddl", "", kUsage, nullptr};

constexpr OptionInfo kOptions[] = {
    {"-o", "FILE", "write the task file to FILE (atomically) instead of standard output"},
};

constexpr ExitInfo kExits[] = {
    {kExitOk, "the task file was written"},
    {kExitErrors, "the HDDL input has errors or is outside the supported fragment"},
    {kExitUsage, "usage error, or a file that cannot be read or written"},
    {kExitInternal, "internal error of coplan"},
};

int run_import_hddl(Args args) {
  OptionParser opts(args);
  std::optional<std::string> out = opts.value("-o");
  if (!out) out = opts.value("--output");
  auto files = opts.positional();
  if (!opts.error().empty()) return usage_error(kImport, opts.error());
  if (files.size() != 2) return usage_error(kImport, "give DOMAIN.hddl and PROBLEM.hddl");
  int exit_code = kExitOk;
  auto input = import_hddl(files[0], files[1], exit_code);
  if (!input) return exit_code;
  const std::string& text = input->translation->text;
  // The translation must be a valid task file; an error here is a fault of the translation.
  FrontEndOptions fe;
  fe.lints = false;
  auto check = run_front_end_texts({{translated_name(files[1]), text}}, fe);
  if (check.diagnostics.has_errors()) {
    std::cerr << "coplan import-hddl: internal error: the translated task file has errors:\n";
    for (const auto& d : check.diagnostics.diagnostics()) {
      std::cerr << "  " << d.code << ": " << d.message << "\n";
    }
    return kExitInternal;
  }
  if (!out || *out == "-") {
    std::cout << text;
    return kExitOk;
  }
  if (std::string error = write_file_atomic(*out, text); !error.empty()) {
    std::cerr << "coplan import-hddl: " << error << "\n";
    return kExitUsage;
  }
  return kExitOk;
}

COPLAN_COMMAND("import-hddl", "translate an HDDL domain and problem into a task file", kUsage,
               run_import_hddl, kOptions, kExits);

}  // namespace
}  // namespace coplan::cli
