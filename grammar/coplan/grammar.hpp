// The Coplan task language as a PEGTL grammar. Rules only: error messages live in errors.hpp,
// the parse tree is selected in compiler/parser. The language is documented in docs/language.md.
#pragma once

#include <tao/pegtl.hpp>

#include "grammar/coplan/terminals.hpp"

namespace coplan::grammar {

namespace pegtl = tao::pegtl;
using pegtl::alnum;
using pegtl::alpha;
using pegtl::any;
using pegtl::digit;
using pegtl::eof;
using pegtl::eolf;
using pegtl::if_must;
using pegtl::list;
using pegtl::must;
using pegtl::not_at;
using pegtl::one;
using pegtl::opt;
using pegtl::plus;
using pegtl::seq;
using pegtl::sor;
using pegtl::space;
using pegtl::star;
using pegtl::until;

// ---- Lexical structure -------------------------------------------------------------------------

struct line_comment : seq<chars<'/', '/'>, until<eolf>> {};
struct block_comment_end : until<chars<'*', '/'>> {};
struct block_comment : if_must<chars<'/', '*'>, block_comment_end> {};
struct comment : sor<line_comment, block_comment> {};
struct skip : fast_skip<block_comment_end, star<sor<plus<space>, comment>>> {};

struct non_ascii : pegtl::utf8::range<0x80, 0x10FFFF> {};
struct ident_first : sor<alpha, one<'_'>, non_ascii> {};
struct ident_other : sor<alnum, one<'_'>, non_ascii> {};

template <typename Word>
struct word : seq<inline_text<Word>, not_at<ident_other>> {};

// Reserved words: they cannot be names because formulas and effects are built from them.
struct reserved : sor<word<TAO_PEGTL_STRING("not")>, word<TAO_PEGTL_STRING("and")>,
                      word<TAO_PEGTL_STRING("or")>, word<TAO_PEGTL_STRING("forall")>,
                      word<TAO_PEGTL_STRING("exists")>, word<TAO_PEGTL_STRING("true")>,
                      word<TAO_PEGTL_STRING("false")>, word<TAO_PEGTL_STRING("when")>> {};
struct identifier
    : fast_identifier<reserved, seq<not_at<reserved>, ident_first, star<ident_other>>> {};

struct exponent : seq<one<'e', 'E'>, opt<one<'+', '-'>>, plus<digit>> {};
struct number_literal : seq<opt<one<'-'>>, plus<digit>, opt<one<'.'>, plus<digit>>, opt<exponent>> {
};
struct escape : seq<one<'\\'>, one<'"', '\\', 'n', 't'>> {};
struct string_char : sor<escape, pegtl::not_one<'"', '\n', '\\'>> {};
struct string_body : seq<star<string_char>, one<'"'>> {};
struct string_literal : if_must<one<'"'>, string_body> {};

// Tokens swallow the white space and comments that follow them.
template <typename Rule>
struct token : seq<Rule, skip> {};
template <char C>
struct sym : token<one<C>> {};
template <typename Word>
struct kw : token<word<Word>> {};

struct name : token<identifier> {};
struct number : token<number_literal> {};
struct string_token : token<string_literal> {};

struct semi : sym<';'> {};
struct comma : sym<','> {};
struct colon : token<seq<one<':'>, not_at<one<'='>>>> {};
struct dot : sym<'.'> {};
struct lparen : sym<'('> {};
struct rparen : sym<')'> {};
struct lbrace : sym<'{'> {};
struct rbrace : sym<'}'> {};
struct assign : token<seq<one<'='>, not_at<one<'='>>>> {};
struct eq_op : token<chars<'=', '='>> {};
struct ne_op : token<chars<'!', '='>> {};

#define COPLAN_KEYWORD(id, text) \
  struct kw_##id : kw<TAO_PEGTL_STRING(text)> {}
COPLAN_KEYWORD(import, "import");
COPLAN_KEYWORD(domain, "domain");
COPLAN_KEYWORD(type, "type");
COPLAN_KEYWORD(kind, "kind");
COPLAN_KEYWORD(object, "object");
COPLAN_KEYWORD(agent, "agent");
COPLAN_KEYWORD(can, "can");
COPLAN_KEYWORD(predicate, "predicate");
COPLAN_KEYWORD(state, "state");
COPLAN_KEYWORD(operator_, "operator");
COPLAN_KEYWORD(by, "by");
COPLAN_KEYWORD(pre, "pre");
COPLAN_KEYWORD(effect, "effect");
COPLAN_KEYWORD(duration, "duration");
COPLAN_KEYWORD(attempts, "attempts");
COPLAN_KEYWORD(variant, "variant");
COPLAN_KEYWORD(given, "given");
COPLAN_KEYWORD(among, "among");
COPLAN_KEYWORD(task, "task");
COPLAN_KEYWORD(choose, "choose");
COPLAN_KEYWORD(threshold, "threshold");
COPLAN_KEYWORD(method, "method");
COPLAN_KEYWORD(for_, "for");
COPLAN_KEYWORD(case_, "case");
COPLAN_KEYWORD(vars, "vars");
COPLAN_KEYWORD(do_, "do");
COPLAN_KEYWORD(parallel, "parallel");
COPLAN_KEYWORD(sequence, "sequence");
COPLAN_KEYWORD(bn, "bn");
COPLAN_KEYWORD(node, "node");
COPLAN_KEYWORD(cpt, "cpt");
COPLAN_KEYWORD(probabilities, "probabilities");
COPLAN_KEYWORD(counts, "counts");
COPLAN_KEYWORD(problem, "problem");
COPLAN_KEYWORD(init, "init");
COPLAN_KEYWORD(tasks, "tasks");
COPLAN_KEYWORD(not_, "not");
COPLAN_KEYWORD(and_, "and");
COPLAN_KEYWORD(or_, "or");
COPLAN_KEYWORD(forall, "forall");
COPLAN_KEYWORD(exists, "exists");
COPLAN_KEYWORD(true_, "true");
COPLAN_KEYWORD(false_, "false");
COPLAN_KEYWORD(when, "when");
#undef COPLAN_KEYWORD

// ---- Names in their roles (distinct rules so that errors can say what was expected) ------------

struct decl_name : name {};
struct type_ref : name {};
struct value_name : name {};
struct param_name : name {};
struct agent_ref : name {};
struct task_ref : name {};
struct case_value : name {};
struct domain_ref : name {};
struct module_path : string_token {};

// ---- Terms and formulas ------------------------------------------------------------------------

struct term;
struct arguments : seq<lparen, opt<list<term, comma>>, must<rparen>> {};
struct term : seq<name, opt<arguments>> {};
struct atom : seq<name, opt<arguments>> {};
struct expected_term : seq<term> {};

struct param : seq<param_name, must<colon>, must<type_ref>> {};
struct params : list<param, comma> {};
struct param_list : seq<must<lparen>, opt<params>, must<rparen>> {};
struct quantified_params : seq<must<lparen>, must<params>, must<rparen>> {};

struct formula;
struct unary_formula;
struct true_formula : seq<kw_true_> {};
struct false_formula : seq<kw_false_> {};
struct expected_formula;
struct paren_formula : if_must<lparen, expected_formula, rparen> {};
struct equal_tail : seq<eq_op, must<expected_term>> {};
struct not_equal_tail : seq<ne_op, must<expected_term>> {};
// `p(x)` alone is an atom; followed by `==` or `!=` it is the left side of a comparison.
struct atom_or_comparison : seq<term, opt<sor<equal_tail, not_equal_tail>>> {};
struct primary_formula : sor<paren_formula, true_formula, false_formula, atom_or_comparison> {};
struct expected_unary : seq<unary_formula> {};
struct not_formula : if_must<kw_not_, expected_unary> {};
struct forall_formula : if_must<kw_forall, quantified_params, expected_unary> {};
struct exists_formula : if_must<kw_exists, quantified_params, expected_unary> {};
struct unary_formula : sor<not_formula, forall_formula, exists_formula, primary_formula> {};
struct and_formula : seq<unary_formula, star<kw_and_, must<expected_unary>>> {};
struct expected_and : seq<and_formula> {};
struct or_formula : seq<and_formula, star<kw_or_, must<expected_and>>> {};
struct formula : seq<or_formula> {};
struct expected_formula : seq<formula> {};

// ---- Declarations ------------------------------------------------------------------------------

struct import_decl : if_must<kw_import, module_path, semi> {};
struct domain_decl : if_must<kw_domain, decl_name, semi> {};

struct supertype : if_must<colon, type_ref> {};
struct value_list : list<value_name, comma> {};
struct enum_values : if_must<assign, lbrace, value_list, rbrace> {};
struct type_decl : if_must<kw_type, decl_name, opt<supertype>, opt<enum_values>, semi> {};
struct kind_decl : if_must<kw_kind, decl_name, opt<supertype>, semi> {};
struct object_names : list<decl_name, comma> {};
struct object_decl : if_must<kw_object, object_names, colon, type_ref, semi> {};
struct capability : name {};
struct capability_list : list<capability, comma> {};
struct capabilities : if_must<kw_can, capability_list> {};
struct agent_decl : if_must<kw_agent, decl_name, colon, type_ref, opt<capabilities>, semi> {};

struct predicate_decl : if_must<kw_predicate, decl_name, param_list, semi> {};
struct state_decl : if_must<kw_state, decl_name, param_list, colon, type_ref, semi> {};

// BN queries: `Network.Node given Node = term, ...`
struct bn_network_ref : name {};
struct bn_node_ref : name {};
struct bn_target : seq<bn_network_ref, must<dot>, must<bn_node_ref>> {};
struct binding : seq<bn_node_ref, must<assign>, must<expected_term>> {};
struct bindings : list<binding, comma> {};
struct bn_query : seq<bn_target, must<kw_given>, must<bindings>> {};

// Operators.
struct performers : list<agent_ref, comma> {};
struct pre_clause : if_must<kw_pre, expected_formula, semi> {};
struct effect;
struct effect_list : until<rbrace, must<effect>> {};
struct effect_block : seq<must<lbrace>, must<effect_list>> {};
struct delete_effect : if_must<kw_not_, atom, semi> {};
struct when_effect : if_must<kw_when, expected_formula, effect_block> {};
struct forall_effect : if_must<kw_forall, quantified_params, effect_block> {};
struct assigned_value : seq<assign, must<expected_term>> {};
// `p(x);` adds a fact; `f(x) = v;` assigns a state variable.
struct atom_effect : seq<atom, opt<assigned_value>, must<semi>> {};
struct effect : sor<delete_effect, when_effect, forall_effect, atom_effect> {};
struct effect_clause : if_must<kw_effect, effect_block> {};
struct duration_clause : if_must<kw_duration, number, semi> {};
struct attempts_clause : if_must<kw_attempts, number, semi> {};
struct among : if_must<kw_among, lbrace, value_list, rbrace> {};
// `threshold P` of a `choose` or a `variant`: below it the choice is asked (docs/language.md).
struct threshold_clause : if_must<kw_threshold, number> {};
struct variant_clause : if_must<kw_variant, bn_query, opt<among>, opt<threshold_clause>, semi> {};
struct operator_item
    : sor<pre_clause, effect_clause, duration_clause, attempts_clause, variant_clause> {};
struct operator_body : until<rbrace, must<operator_item>> {};
struct operator_decl
    : if_must<kw_operator_, decl_name, param_list, kw_by, performers, lbrace, operator_body> {};

// Tasks and methods.
struct choose_clause : if_must<kw_choose, bn_query, opt<threshold_clause>> {};
struct task_decl : if_must<kw_task, decl_name, param_list, opt<choose_clause>, semi> {};

struct block;
struct task_call : seq<task_ref, must<arguments>> {};
struct call_step : seq<task_call, must<semi>> {};
struct parallel_step : if_must<kw_parallel, block> {};
struct sequence_step : if_must<kw_sequence, block> {};
struct step : sor<parallel_step, sequence_step, call_step> {};
struct step_list : until<rbrace, must<step>> {};
struct block : seq<must<lbrace>, must<step_list>> {};

struct method_arg_list : list<param_name, comma> {};
struct method_args : seq<must<lparen>, opt<method_arg_list>, must<rparen>> {};
struct case_clause : if_must<kw_case_, case_value> {};
struct vars_clause : if_must<kw_vars, params, semi> {};
struct do_clause : if_must<kw_do_, block> {};
struct method_item : sor<vars_clause, pre_clause, do_clause> {};
struct method_body : until<rbrace, must<method_item>> {};
struct method_decl : if_must<kw_method, decl_name, kw_for_, task_ref, method_args, opt<case_clause>,
                             lbrace, method_body> {};

// Bayesian networks.
struct node_values : if_must<lbrace, value_list, rbrace> {};
struct node_type : if_must<colon, type_ref> {};
struct node_domain : sor<node_type, node_values> {};
struct parent_list : list<bn_node_ref, comma> {};
struct node_parents : if_must<kw_given, parent_list> {};
struct node_decl : if_must<kw_node, decl_name, node_domain, opt<node_parents>, semi> {};
struct cpt_target : seq<bn_node_ref, opt<dot, must<bn_node_ref>>> {};
struct probabilities_kind : seq<kw_probabilities> {};
struct counts_kind : seq<kw_counts> {};
struct cpt_kind : sor<probabilities_kind, counts_kind> {};
struct row_key : seq<list<value_name, comma>, colon> {};
struct row_values : list<number, comma> {};
struct cpt_row : seq<opt<row_key>, must<row_values>, must<semi>> {};
struct cpt_body : until<rbrace, must<cpt_row>> {};
struct cpt_decl : if_must<kw_cpt, cpt_target, cpt_kind, lbrace, cpt_body> {};
struct bn_item : sor<node_decl, cpt_decl> {};
struct bn_body : until<rbrace, must<bn_item>> {};
struct bn_decl : if_must<kw_bn, decl_name, lbrace, bn_body> {};

// Initial state and problems. `not p(x);` undoes a fact of the domain's init in a problem's init
// (docs/language.md, State); sema rejects it elsewhere and with a value.
struct fact_negation : seq<kw_not_> {};
struct fact : seq<opt<fact_negation>, atom, opt<assigned_value>, must<semi>> {};
struct fact_list : until<rbrace, must<fact>> {};
struct init_block : if_must<kw_init, lbrace, fact_list> {};
struct tasks_block : if_must<kw_tasks, block> {};
struct problem_item : sor<object_decl, agent_decl, init_block, tasks_block> {};
struct problem_body : until<rbrace, must<problem_item>> {};
struct problem_decl : if_must<kw_problem, decl_name, kw_for_, domain_ref, lbrace, problem_body> {};

struct declaration : sor<import_decl, domain_decl, type_decl, kind_decl, object_decl, agent_decl,
                         predicate_decl, state_decl, operator_decl, task_decl, method_decl, bn_decl,
                         cpt_decl, init_block, problem_decl> {};

// One top-level declaration; the parser calls it repeatedly and resynchronises after an error.
struct one_declaration : must<declaration> {};
// The whole file, for grammar analysis and for tools that want one rule.
struct file : seq<skip, until<eof, must<declaration>>> {};

}  // namespace coplan::grammar
