// The pages of the HDDL codes (docs/errors/E09xx.md): the first `hddl` block of each produces
// the code and the second (the corrected one) no error. The domain and problem of a block are
// its two (define ...) forms; the plans of E0908 and E0909 are checked against the corrected
// domain and problem of E0902.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "compiler/diagnostics/codes.hpp"
#include "compiler/hddl/translate.hpp"
#include "compiler/hddl/verify.hpp"

namespace hddl_docs_test {

std::vector<std::string> hddl_blocks(std::string_view page) {
  std::vector<std::string> out;
  const std::string open = "```hddl\n";
  for (auto at = page.find(open); at != std::string_view::npos; at = page.find(open, at)) {
    at += open.size();
    auto end = page.find("```", at);
    if (end == std::string_view::npos) break;
    out.emplace_back(page.substr(at, end - at));
    at = end + 3;
  }
  return out;
}

coplan::hddl::ImportResult import_block(const std::string& block) {
  auto second = block.find("(define", 1);
  EXPECT_NE(second, std::string::npos) << block;
  return coplan::hddl::import_texts("domain.hddl", block.substr(0, second), "problem.hddl",
                                    block.substr(second));
}

std::vector<std::string> codes(const coplan::DiagnosticSink& sink) {
  std::vector<std::string> out;
  for (const auto& d : sink.diagnostics()) out.push_back(d.code);
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& c : v) s += c + " ";
  return s;
}

TEST(HddlDocs, ExamplesProduceTheirCodeAndCorrectionsHaveNoError) {
  int checked = 0;
  auto base_blocks = hddl_blocks(coplan::diagnostic_explanation("E0902"));
  ASSERT_GE(base_blocks.size(), 2u) << coplan::diagnostic_explanation("E0902");
  auto base = import_block(base_blocks[1]);
  ASSERT_TRUE(base.translation) << joined(codes(base.diagnostics));
  for (const auto& c : coplan::all_diagnostic_codes()) {
    std::string code(c.code);
    if (code.rfind("E09", 0) != 0) continue;
    auto blocks = hddl_blocks(coplan::diagnostic_explanation(code));
    ASSERT_GE(blocks.size(), 2u) << code;
    if (code == "E0908" || code == "E0909") {
      for (int i = 0; i < 2; ++i) {
        coplan::DiagnosticSink sink;
        uint32_t f = base.sources.add(code + ".plan", blocks[i]);
        auto v = coplan::hddl::verify_plan(*base.domain, *base.problem, base.sources, f, sink);
        if (i == 0) {
          EXPECT_FALSE(v.valid) << code;
          EXPECT_EQ(joined(codes(sink)), code + " ") << code;
        } else {
          EXPECT_TRUE(v.valid) << code << ": " << joined(codes(sink));
        }
      }
    } else {
      auto bad = import_block(blocks[0]);
      auto found = codes(bad.diagnostics);
      EXPECT_NE(std::find(found.begin(), found.end(), code), found.end())
          << code << " example gives " << joined(found);
      auto good = import_block(blocks[1]);
      EXPECT_FALSE(good.diagnostics.has_errors())
          << code << " correction gives " << joined(codes(good.diagnostics));
      EXPECT_TRUE(good.translation) << code;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 9);
}

}  // namespace hddl_docs_test
