#include "runtime/report/graph_render.hpp"

#include <graphviz/cgraph.h>
#include <graphviz/gvc.h>

#include <algorithm>
#include <mutex>
#include <vector>

// Graphviz 2.42 and the fontconfig it draws text with keep memory from every layout that they
// never free (their own caches, and leaks in gvLayout and gvRenderData with agclose and
// gvFreeLayout called), which LeakSanitizer would report against every test that renders.
// Reports inside those libraries are suppressed; Coplan's own allocations are still checked.
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define COPLAN_REPORT_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(COPLAN_REPORT_ASAN)
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libgvc.so\nleak:libcgraph.so\nleak:libcdt.so\nleak:libgvplugin_\n"
         "leak:libfontconfig.so\nleak:libpango\nleak:libcairo\nleak:libgd.so\n";
}
#endif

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

// Graphviz 2.42 writes the clusters of a graph in an order that varies between layouts in one
// process (their drawing is the same): they are put back in the order of their ids here, so that
// equal DOT gives equal SVG. The cluster groups come first in the page's group, one after the
// other.
std::string clusters_in_order(const std::string& svg) {
  const std::string open = "<g id=\"", cluster = "class=\"cluster";
  std::size_t first = std::string::npos, end = 0;
  std::vector<std::pair<std::string, std::string>> blocks;  // sort key, text
  for (std::size_t at = svg.find(open); at != std::string::npos; at = svg.find(open, end)) {
    const std::size_t tag_end = svg.find('>', at);
    if (tag_end == std::string::npos ||
        svg.compare(svg.find(' ', at + 3) + 1, cluster.size(), cluster) != 0) {
      if (first != std::string::npos) break;  // past the clusters
      end = tag_end == std::string::npos ? svg.size() : tag_end;
      continue;
    }
    if (first != std::string::npos && at != end) break;  // not contiguous: leave the rest
    const std::size_t close = svg.find("</g>\n", at);
    if (close == std::string::npos || svg.find(open, at + 1) < close) return svg;  // nested: as is
    if (first == std::string::npos) first = at;
    end = close + 5;
    const std::string id =
        svg.substr(at + open.size(), svg.find('"', at + open.size()) - at - open.size());
    std::size_t digits = id.find_first_of("0123456789");
    std::string key =
        digits == std::string::npos
            ? id
            : id.substr(0, digits) +
                  std::string(12 - std::min<std::size_t>(12, id.size() - digits), '0') +
                  id.substr(digits);
    blocks.emplace_back(key, svg.substr(at, end - at));
  }
  if (blocks.size() < 2) return svg;
  std::stable_sort(blocks.begin(), blocks.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string out = svg.substr(0, first);
  for (const auto& b : blocks) out += b.second;
  return out + svg.substr(end);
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
      out = std::string(data, length);
      if (format == "svg") out = clusters_in_order(*out);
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
