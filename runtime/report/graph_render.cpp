#include "runtime/report/graph_render.hpp"

#include <graphviz/cgraph.h>
#include <graphviz/gvc.h>

#include <mutex>

namespace coplan::report {

namespace {

std::mutex& graphviz_mutex() {
  static std::mutex m;
  return m;
}

// Graphviz reports errors and warnings through agerr: kept here, not printed.
std::string& graphviz_messages() {
  static std::string messages;
  return messages;
}

int keep_message(char* text) {
  graphviz_messages() += text;
  return 0;
}

GVC_t* context() {
  static GVC_t* gvc = [] {
    agseterrf(keep_message);
    agseterr(AGERR);  // warnings are not failures
    return gvContext();
  }();
  return gvc;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

std::optional<std::string> render_dot(const std::string& dot, std::string_view format,
                                      std::string& error) {
  if (format != "svg" && format != "png") {
    error = "cannot render to '" + std::string(format) + "' (svg, png)";
    return std::nullopt;
  }
  std::lock_guard lock(graphviz_mutex());
  GVC_t* gvc = context();
  graphviz_messages().clear();
  agreseterrors();
  Agraph_t* g = agmemread(dot.c_str());
  if (!g) {
    error = "Graphviz could not read the drawing: " + trimmed(graphviz_messages());
    return std::nullopt;
  }
  std::optional<std::string> out;
  if (gvLayout(gvc, g, "dot") != 0) {
    error =
        "Graphviz could not lay out the drawing (is its dot plugin installed? `dot -c` "
        "registers the plugins): " +
        trimmed(graphviz_messages());
  } else {
    char* data = nullptr;
    unsigned int length = 0;
    const std::string name(format);
    if (gvRenderData(gvc, g, name.c_str(), &data, &length) != 0 || !data) {
      error = "Graphviz could not render " + name + " (is its plugin for " + name +
              " installed?): " + trimmed(graphviz_messages());
    } else {
      out.emplace(data, length);
    }
    if (data) gvFreeRenderData(data);
    gvFreeLayout(gvc, g);
  }
  agclose(g);
  return out;
}

std::string svg_element(const std::string& svg) {
  std::size_t start = svg.find("<svg");
  return start == std::string::npos ? svg : svg.substr(start);
}

}  // namespace coplan::report
