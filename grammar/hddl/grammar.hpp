// The lexical and bracket grammar of HDDL (the hierarchical planning language of the IPC 2020
// hierarchical track) as PEGTL rules. Rules only: the error messages are in errors.hpp. The
// grammar reads the text as a flat stream of tokens (parentheses, symbols) and comments, without
// recursion, so nesting depth never uses the parser's stack; compiler/hddl/parser.cpp pairs the
// parentheses and reads the HDDL structure from the tree. The language is in docs/hddl.md.
#pragma once

#include <tao/pegtl.hpp>

namespace coplan::hddl_grammar {

namespace pegtl = tao::pegtl;

// `;` starts a comment that runs to the end of the line.
struct comment : pegtl::seq<pegtl::one<';'>, pegtl::until<pegtl::eolf>> {};
struct skip : pegtl::star<pegtl::sor<pegtl::plus<pegtl::space>, comment>> {};

struct open : pegtl::one<'('> {};
struct close : pegtl::one<')'> {};
// A name (`drive`, `city-loc-1`), a variable (`?v`), a keyword (`:action`), a number or one of
// the operators HDDL uses (`=`, `<`, `>`, `-`). HDDL is case-insensitive; the parser folds case.
struct symbol_char
    : pegtl::sor<pegtl::alnum, pegtl::one<'-', '_', '?', ':', '=', '<', '>', '+', '*', '/', '.',
                                          '!', '@', '#', '$', '%', '&', '^', '~', '\''>> {};
struct symbol : pegtl::plus<symbol_char> {};
struct token : pegtl::sor<open, close, symbol> {};
// After the last token: the end of the text. Anything else is a character HDDL does not use.
struct end_of_text : pegtl::eof {};
struct file : pegtl::seq<skip, pegtl::star<token, skip>, pegtl::must<end_of_text>> {};

}  // namespace coplan::hddl_grammar
