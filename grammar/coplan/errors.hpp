// Error messages of the Coplan grammar, one per rule that a `must<>` may fail on. The parser
// appends what it found at the error position. Rules without an entry report "syntax error".
#pragma once

#include "grammar/coplan/grammar.hpp"

namespace coplan::grammar {

template <typename Rule>
inline constexpr const char* error_message = nullptr;

#define COPLAN_ERROR(rule, text) \
  template <>                    \
  inline constexpr const char* error_message<rule> = text

COPLAN_ERROR(block_comment_end, "unterminated block comment: close it with '*/'");
COPLAN_ERROR(string_body, "unterminated string: close it with '\"' on the same line");
COPLAN_ERROR(lparen, "expected '('");
COPLAN_ERROR(rparen, "expected ')'");
COPLAN_ERROR(lbrace, "expected '{'");
COPLAN_ERROR(rbrace, "expected '}'");
COPLAN_ERROR(semi, "expected ';' to end the statement");
COPLAN_ERROR(colon, "expected ':'");
COPLAN_ERROR(dot, "expected '.' between network and node, as in Human.Action");
COPLAN_ERROR(assign, "expected '='");
COPLAN_ERROR(expected_term,
             "expected a term: a variable, a constant or a state variable such as position(p)");
COPLAN_ERROR(type_ref, "expected a type name");
COPLAN_ERROR(params, "expected parameters, as in (a: Arm, p: Part)");
COPLAN_ERROR(expected_unary, "expected a condition, such as holding(a, p), not free(a) or x == y");
COPLAN_ERROR(expected_and, "expected a condition, such as holding(a, p), not free(a) or x == y");
COPLAN_ERROR(expected_formula,
             "expected a condition, such as holding(a, p), not free(a) or x == y");
COPLAN_ERROR(module_path, "expected a module path string, as in import \"std/assembly\";");
COPLAN_ERROR(decl_name, "expected a name for the declaration");
COPLAN_ERROR(value_list, "expected a comma-separated list of value names");
COPLAN_ERROR(object_names, "expected one or more object names");
COPLAN_ERROR(capability_list, "expected the operators this agent can perform after 'can'");
COPLAN_ERROR(kw_by,
             "expected 'by' and the parameter(s) naming the agent(s) that perform the operator");
COPLAN_ERROR(performers, "expected the performing agent parameter(s) after 'by'");
COPLAN_ERROR(operator_item,
             "expected an operator clause (pre, effect, duration, attempts or variant) or '}'");
COPLAN_ERROR(
    effect,
    "expected an effect: p(x); not p(x); f(x) = v; when COND { ... } or forall (x: T) { ... }");
COPLAN_ERROR(
    effect_list,
    "expected an effect: p(x); not p(x); f(x) = v; when COND { ... } or forall (x: T) { ... }");
COPLAN_ERROR(atom, "expected a predicate, as in holding(a, p)");
COPLAN_ERROR(number, "expected a number");
COPLAN_ERROR(bn_query, "expected a BN query: Network.Node given Node = value, ...");
COPLAN_ERROR(bn_target, "expected Network.Node, as in Human.Action");
COPLAN_ERROR(kw_given, "expected 'given' and the evidence, as in given ObjectId = p");
COPLAN_ERROR(bindings, "expected evidence bindings: Node = value, ...");
COPLAN_ERROR(bn_node_ref, "expected a BN node name");
COPLAN_ERROR(task_ref, "expected a task name");
COPLAN_ERROR(kw_for_, "expected 'for': methods say 'for TASK(args)', problems say 'for DOMAIN'");
COPLAN_ERROR(method_args, "expected the task's arguments, as in (p)");
COPLAN_ERROR(case_value, "expected the BN outcome this method handles, as in case Support");
COPLAN_ERROR(method_item, "expected a method clause (vars, pre or do) or '}'");
COPLAN_ERROR(
    step,
    "expected a subtask call such as get(a, p);, a parallel { } or sequence { } block, or '}'");
COPLAN_ERROR(
    step_list,
    "expected a subtask call such as get(a, p);, a parallel { } or sequence { } block, or '}'");
COPLAN_ERROR(arguments, "expected '(' and the call's arguments");
COPLAN_ERROR(node_domain, "expected the node's values: ': Type' or '{ value, ... }'");
COPLAN_ERROR(parent_list, "expected parent node names after 'given'");
COPLAN_ERROR(cpt_target, "expected the node the table belongs to: cpt Action or cpt Human.Action");
COPLAN_ERROR(cpt_kind, "expected 'probabilities' or 'counts' after the table's node");
COPLAN_ERROR(cpt_row,
             "expected a table row: parent values, ':' and one number per value, as in CF, table: "
             "0.1, 0.9;");
COPLAN_ERROR(row_values, "expected the row's numbers, one per value of the node");
COPLAN_ERROR(bn_item, "expected 'node' or 'cpt' or '}'");
COPLAN_ERROR(fact, "expected an initial fact: p(x); f(x) = v; or, in a problem, not p(x);");
COPLAN_ERROR(fact_list, "expected an initial fact: p(x); f(x) = v; or, in a problem, not p(x);");
COPLAN_ERROR(problem_item, "expected object, agent, init or tasks, or '}'");
COPLAN_ERROR(domain_ref, "expected the domain's name");
COPLAN_ERROR(value_name, "expected a value name");
COPLAN_ERROR(param_name, "expected a parameter name");
COPLAN_ERROR(declaration,
             "expected a declaration: import, domain, type, kind, object, agent, predicate, state, "
             "operator, task, method, bn, cpt, init or problem");
#undef COPLAN_ERROR

// The control class the parser runs the grammar with: errors carry the table's messages.
template <typename Rule>
struct control : pegtl::normal<Rule> {
  template <typename Input, typename... States>
  [[noreturn]] static void raise(const Input& in, States&&...) {
    if constexpr (error_message<Rule> != nullptr) {
      throw pegtl::parse_error(error_message<Rule>, in);
    } else {
      throw pegtl::parse_error("syntax error", in);
    }
  }
};

}  // namespace coplan::grammar
