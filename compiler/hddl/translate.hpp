// Translation of an HDDL domain and problem into one Coplan task file, which the normal front end
// checks and the normal planner solves. The rules (names, types, the performer, the goal) are in
// docs/hddl.md. Problems the translation finds (unknown names, arities, types) are reported at
// their place in the HDDL files, so the text it produces passes `coplan check`.
#pragma once

#include <map>
#include <optional>
#include <string>

#include "compiler/diagnostics/diagnostic.hpp"
#include "compiler/hddl/ast.hpp"

namespace coplan::hddl {

// HDDL names (lower case) and the Coplan names they became, both ways, for one kind of name.
struct NameMap {
  std::map<std::string, std::string> to_coplan;
  std::map<std::string, std::string> to_hddl;
};

struct Translation {
  std::string text;  // the Coplan task file: the domain and the problem
  NameMap types, objects, predicates, tasks, actions, methods;
  std::string performer;      // the agent every operator takes as its first argument
  std::string goal_operator;  // the operator that checks the goal last; empty without a goal
  // The operator a method without subtasks calls, so that its task is in the plan's tree.
  std::string empty_operator;
  std::string problem;  // the Coplan name of the problem
};

std::optional<Translation> translate(const Domain& domain, const Problem& problem,
                                     DiagnosticSink& sink);

// The domain and the problem read from their files and translated; diagnostics (with the files
// in `sources`) of every step.
struct ImportResult {
  SourceManager sources;
  DiagnosticSink diagnostics;
  std::optional<Domain> domain;
  std::optional<Problem> problem;
  std::optional<Translation> translation;
  bool io_error = false;  // a file could not be read (exit code 2)
};
ImportResult import_files(const std::string& domain_path, const std::string& problem_path);
// The same from texts in memory (tests, editors); the paths are the names diagnostics show.
ImportResult import_texts(const std::string& domain_path, std::string domain_text,
                          const std::string& problem_path, std::string problem_text);
// Reads a file as HDDL input: a regular file, UTF-8 without NUL bytes. Adds it to `sources`
// (also on failure, empty, so a diagnostic can name it); false with the error reported.
bool read_hddl_file(const std::string& path, SourceManager& sources, DiagnosticSink& sink,
                    uint32_t& file);

}  // namespace coplan::hddl
