// Rendering DOT text with Graphviz's library (libgvc): the `dot` layout, then SVG or PNG. One
// Graphviz context for the process, used under a lock (the library is not thread-safe).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace coplan::report {

// `format` is "svg" or "png". On failure returns nullopt and sets `error` to what Graphviz
// reported (a syntax error of the DOT text, a missing plugin).
std::optional<std::string> render_dot(const std::string& dot, std::string_view format,
                                      std::string& error);

// The SVG of render_dot without its XML prolog and DOCTYPE, for inlining in an HTML page.
std::string svg_element(const std::string& svg);

}  // namespace coplan::report
