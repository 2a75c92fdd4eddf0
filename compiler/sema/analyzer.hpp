// Internal to sema: the analyzer shared by the declaration, body, network and lint passes.
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <unordered_set>

#include "compiler/sema/model.hpp"

namespace coplan::sema {

// Variables in scope while checking a formula, an effect or a method body.
struct Scope {
  struct Var {
    std::string_view name;  // the AST's name, which outlives the analysis
    int type = kNone;
    SourceRange range;
    char* used = nullptr;  // set to 1 when the variable is read
  };
  std::vector<Var> vars;
  const Scope* parent = nullptr;
  uint32_t module = 0;
  int problem = kNone;
  bool constants_only = false;  // initial facts and problem tasks take no variables

  const Var* find(std::string_view name) const;
};

// Sets a flag of the model (used, added, reached, queried) that checks running on several
// threads may set at once.
inline void set_flag(bool& flag) {
  std::atomic_ref<bool>(flag).store(true, std::memory_order_relaxed);
}

class Analyzer {
 public:
  Analyzer(const Program& program, DiagnosticSink& sink, Model& model)
      : program_(program), sink_(sink), m_(model) {}
  // A helper of `root` on another thread, reporting into `sink`.
  Analyzer(Analyzer& root, DiagnosticSink& sink)
      : program_(root.program_),
        sink_(sink),
        m_(root.m_),
        poisoned_(root.poisoned_),
        root_(&root) {}

  void run(const AnalyzeOptions& options);

  // check(analyzer, i) for every i below n, in contiguous ranges on several threads when n is
  // large. Each range has an analyzer and a sink of its own, and the sinks join this one's in
  // order, so the diagnostics are those of one loop. A check may change only the i-th entity
  // and, through set_flag, the model's flags.
  void for_each(std::size_t n, const std::function<void(Analyzer&, std::size_t)>& check);

  // ---- declarations (sema/declarations.cpp)
  void collect();
  void reserve_tables();
  void declare(std::string_view name, SymbolKind kind, int index, uint32_t module,
               SourceRange range);
  void resolve_types();
  void resolve_signatures();
  void resolve_operator(Operator& op);
  int resolve_type(const ast::Name& name, uint32_t module);
  const Symbol* lookup(const ast::Name& name, uint32_t module, SymbolKind kind, bool report = true);
  // Reports E0102 for `name` and returns it (nullptr when nothing was reported: a poisoned name).
  Diagnostic* report_unknown(const ast::Name& name, uint32_t module, std::string_view what,
                             const std::function<bool(const Symbol&)>& fits);
  void report_unknown_task(const Method& method);

  // ---- bodies (sema/bodies.cpp)
  void check_bodies();
  void check_operator(Operator& op);
  // A `threshold` of a `choose` or a `variant`: a probability, 0 to 1 (E0005 above, E0407 below).
  void check_threshold(const ast::NumberClause& threshold);
  void check_method(Method& method);
  void check_problem(int index);
  void check_init(const ast::Fact& fact, const Scope& scope);
  int term_type(const ast::Term& term, const Scope& scope);
  int object_in_scope(const ast::Name& name, const Scope& scope);
  void check_atom(const ast::Atom& atom, const Scope& scope, bool as_condition);
  void check_formula(const ast::Formula& f, const Scope& scope);
  void check_effect(const ast::Effect& e, const Scope& scope);
  void check_step(const ast::Step& step, const Scope& scope, int method);
  void check_call(const ast::Step& step, const Scope& scope, int method);
  void check_args(const ast::List<ast::Term>& args, const std::vector<int>& types,
                  const ast::Name& callee, SourceRange range, const Scope& scope);
  Scope params_scope(const ast::List<ast::Param>& params, uint32_t module, std::vector<int>* types,
                     const Scope* parent, std::vector<char>* used);
  void check_shadowing(const ast::Name& name, const Scope* outer, uint32_t module);

  // ---- networks (sema/networks.cpp)
  void check_networks();
  void check_network(Network& net);
  void attach_cpt(const ast::CptDecl& cpt, uint32_t module, Network* owner);
  void check_cpt(const Network& net, const BnNode& node);
  void check_problem_objects();
  void check_query(const ast::BnQuery& q, const Scope& scope, int* network, int* node);
  std::optional<std::size_t> value_index(const BnNode& node, std::string_view value) const;

  // Declarations dropped at syntax errors may have used, added, reached or queried what they
  // mention, and may have been a task's method: the lints say nothing of those.
  void mark_dropped_uses();

  // ---- lints (sema/lints.cpp)
  void lint();

  const Program& program_;
  DiagnosticSink& sink_;
  Model& m_;
  std::vector<std::string> poisoned_;
  // Names mentioned by declarations dropped at syntax errors, and the tasks of dropped methods
  // (ast::Module::rejected_words, rejected_method_tasks); read by the root analyzer only.
  std::unordered_set<std::string_view> dropped_words_, dropped_method_tasks_;
  std::vector<std::pair<const ast::CptDecl*, uint32_t>> top_level_cpts_;
  // Uses of method variables and operator parameters, for W0101.
  std::vector<std::vector<char>> method_var_used_;
  std::vector<std::vector<char>> operator_param_used_;
  Analyzer* root_ = this;  // the analyzer whose tables helpers share
  AnalyzeOptions options_;

  bool poisoned(std::string_view name) const;
};

// Levenshtein distance, capped for speed.
std::size_t edit_distance(std::string_view a, std::string_view b);
// "a Part", "an Arm".
std::string with_article(std::string_view noun);
std::string join(const std::vector<std::string>& items, std::string_view sep = ", ");
std::string join(const std::vector<ast::NameText>& items, std::string_view sep = ", ");

}  // namespace coplan::sema
