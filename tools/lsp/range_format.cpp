// textDocument/rangeFormatting: `coplan fmt`'s layout for the lines of a range. The whole file
// is formatted, the changed lines are found by a line diff, and the changes that touch the
// range's lines are the edits.
#include "compiler/format/formatter.hpp"
#include "tools/lsp/server.hpp"
#include "tools/lsp/text.hpp"

namespace coplan::lsp {

using nlohmann::json;

namespace {

// The lines of a text, each with its '\n' (the last one without, when the text has none).
std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> out;
  for (std::size_t at = 0; at < text.size();) {
    std::size_t nl = text.find('\n', at);
    std::size_t end = nl == std::string_view::npos ? text.size() : nl + 1;
    out.push_back(text.substr(at, end - at));
    at = end;
  }
  return out;
}

struct Hunk {
  std::size_t a0, a1;  // lines of the original replaced
  std::size_t b0, b1;  // by these lines of the formatted text
};

// The hunks turning `a` into `b`: the common lines are a longest common subsequence within the
// part that differs (bounded; beyond it, that part is one hunk).
std::vector<Hunk> diff(const std::vector<std::string_view>& a,
                       const std::vector<std::string_view>& b) {
  std::size_t pre = 0;
  while (pre < a.size() && pre < b.size() && a[pre] == b[pre]) ++pre;
  std::size_t suf = 0;
  while (suf < a.size() - pre && suf < b.size() - pre &&
         a[a.size() - 1 - suf] == b[b.size() - 1 - suf]) {
    ++suf;
  }
  std::size_t n = a.size() - pre - suf, m = b.size() - pre - suf;
  if (n == 0 && m == 0) return {};
  if (n * m > 4'000'000 || n == 0 || m == 0) return {{pre, pre + n, pre, pre + m}};
  // lcs[i][j]: of a[pre+i..], b[pre+j..].
  std::vector<uint32_t> lcs((n + 1) * (m + 1), 0);
  auto at = [&](std::size_t i, std::size_t j) -> uint32_t& { return lcs[i * (m + 1) + j]; };
  for (std::size_t i = n; i-- > 0;) {
    for (std::size_t j = m; j-- > 0;) {
      at(i, j) =
          a[pre + i] == b[pre + j] ? at(i + 1, j + 1) + 1 : std::max(at(i + 1, j), at(i, j + 1));
    }
  }
  std::vector<Hunk> out;
  std::size_t i = 0, j = 0;
  while (i < n || j < m) {
    if (i < n && j < m && a[pre + i] == b[pre + j]) {
      ++i, ++j;
      continue;
    }
    Hunk h{pre + i, pre + i, pre + j, pre + j};
    while ((i < n || j < m) && !(i < n && j < m && a[pre + i] == b[pre + j])) {
      if (j < m && (i == n || at(i, j + 1) >= at(i + 1, j))) {
        ++j;
      } else {
        ++i;
      }
    }
    h.a1 = pre + i;
    h.b1 = pre + j;
    out.push_back(h);
  }
  return out;
}

}  // namespace

json range_formatting(const Server& server, const json& params) {
  const std::string& uri = params.at("textDocument").at("uri").get_ref<const std::string&>();
  const Document* doc = server.documents().find(uri);
  const SyntaxTree* tree = server.syntax(uri);
  if (!doc || !tree || tree->has_errors()) return json::array();
  const auto& r = params.at("range");
  std::size_t first = r.at("start").at("line").get<uint32_t>();
  std::size_t last = r.at("end").at("line").get<uint32_t>();
  // A range ending at the start of a line does not take that line.
  if (last > first && r.at("end").at("character").get<uint32_t>() == 0) --last;
  std::string formatted = format_module(tree->module(), doc->text);
  auto a = split_lines(doc->text);
  auto b = split_lines(formatted);
  // A hunk that replaces as many lines as it puts is a change of each line on its own: one
  // line of the range is formatted without its neighbours.
  std::vector<Hunk> hunks;
  for (const Hunk& h : diff(a, b)) {
    if (h.a1 - h.a0 == h.b1 - h.b0) {
      for (std::size_t k = 0; k < h.a1 - h.a0; ++k) {
        if (a[h.a0 + k] != b[h.b0 + k])
          hunks.push_back({h.a0 + k, h.a0 + k + 1, h.b0 + k, h.b0 + k + 1});
      }
    } else {
      hunks.push_back(h);
    }
  }
  json edits = json::array();
  for (const Hunk& h : hunks) {
    // A hunk touches the range when one of its lines is in it (an insertion: its place).
    std::size_t lo = h.a0, hi = h.a1 > h.a0 ? h.a1 - 1 : h.a0;
    if (hi < first || lo > last) continue;
    std::string text;
    for (std::size_t k = h.b0; k < h.b1; ++k) text += b[k];
    // The edit ends at the start of the line after the hunk; past the last line, at its end.
    json end;
    if (h.a1 < a.size() || (!a.empty() && a.back().ends_with('\n'))) {
      end = {{"line", h.a1}, {"character", 0}};
    } else {
      Position p = position_at(doc->text, doc->text.size());
      end = {{"line", p.line}, {"character", p.character}};
    }
    edits.push_back({{"range", {{"start", {{"line", h.a0}, {"character", 0}}}, {"end", end}}},
                     {"newText", text}});
  }
  return edits;
}

}  // namespace coplan::lsp
