// Language server: the message loop of `coplan lsp` (Server::post and Server::run) coalesces
// bursts of changes (only the latest version is analysed, and no publish follows a later
// change), honours $/cancelRequest, answers the syntax-only requests without waiting for the
// analysis, and keeps answering under rapid edits of a large document mixed with garbage; the
// diagnostics written directly as text are the JSON the message would dump to.
#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <sstream>
#include <thread>

#include "tools/lsp/client.hpp"
#include "tools/lsp/transport.hpp"

namespace lsp_responsive_test {

using coplan::lsp::Client;
using coplan::lsp::Frame;
using coplan::lsp::Server;
using nlohmann::json;

const std::string kUri = "file:///tmp/coplan-responsive/doc.task";

std::size_t cases(std::size_t in_suite) {
  const char* env = std::getenv("COPLAN_LSP_CASES");
  return env ? std::strtoul(env, nullptr, 10) : in_suite;
}

Frame frame_of(const json& message) {
  Frame f;
  f.body = message.dump();
  return f;
}

json notification(const std::string& method, json params) {
  return {{"jsonrpc", "2.0"}, {"method", method}, {"params", std::move(params)}};
}

json request(json id, const std::string& method, json params) {
  return {{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", std::move(params)}};
}

json open_message(const std::string& text, long long version = 1) {
  return notification(
      "textDocument/didOpen",
      {{"textDocument",
        {{"uri", kUri}, {"languageId", "coplan"}, {"version", version}, {"text", text}}}});
}

json change_message(const std::string& text, long long version) {
  return notification("textDocument/didChange",
                      {{"textDocument", {{"uri", kUri}, {"version", version}}},
                       {"contentChanges", json::array({{{"text", text}}})}});
}

// A document with one error that names its version, so that a publish tells which text it is of.
std::string text_of_version(long long v) {
  return "type Part;\npredicate loose_" + std::to_string(v) + "(p: Prt" + std::to_string(v) +
         ");\n";
}

std::vector<json> publishes(const std::vector<json>& received, const std::string& uri) {
  std::vector<json> out;
  for (const auto& m : received) {
    if (m.value("method", "") == "textDocument/publishDiagnostics" &&
        m["params"].value("uri", "") == uri) {
      out.push_back(m["params"]);
    }
  }
  return out;
}

const json* response(const std::vector<json>& received, const json& id) {
  for (const auto& m : received) {
    if (m.contains("id") && m["id"] == id && !m.contains("method")) return &m;
  }
  return nullptr;
}

bool mentions(const json& diagnostics, const std::string& word) {
  return diagnostics.dump().find(word) != std::string::npos;
}

// Posts everything, then runs: every message is waiting when the loop starts.
void post_and_run(Server& server, const std::vector<json>& messages) {
  for (const auto& m : messages) server.post(frame_of(m));
  server.end_of_input();
  server.run();
}

TEST(LspResponsive, BurstOfChangesPublishesTheLastVersionOnly) {
  Client c;
  c.start();
  std::vector<json> burst = {open_message(text_of_version(1))};
  for (long long v = 2; v <= 11; ++v) burst.push_back(change_message(text_of_version(v), v));
  post_and_run(c.server(), burst);
  auto p = publishes(c.received(), kUri);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0]["version"], 11);
  EXPECT_TRUE(mentions(p[0]["diagnostics"], "Prt11")) << p[0].dump();
}

TEST(LspResponsive, PublishesInOrderWhileChangesArrive) {
  // Changes posted from another thread while the server analyses: whatever is skipped, the
  // versions published only go up, and the last one published is the last one sent.
  std::mt19937 rng(20261218);
  for (std::size_t n = 0; n < cases(8); ++n) {
    Client c;
    c.start();
    long long last = 2 + static_cast<long long>(rng() % 20);
    std::vector<int> pauses;
    for (long long v = 1; v <= last; ++v) pauses.push_back(static_cast<int>(rng() % 3));
    std::thread client([&] {
      c.server().post(frame_of(open_message(text_of_version(1))));
      for (long long v = 2; v <= last; ++v) {
        std::this_thread::sleep_for(std::chrono::milliseconds(pauses[v - 1]));
        c.server().post(frame_of(change_message(text_of_version(v), v)));
      }
      c.server().end_of_input();
    });
    c.server().run();
    client.join();
    auto p = publishes(c.received(), kUri);
    ASSERT_FALSE(p.empty());
    for (std::size_t i = 1; i < p.size(); ++i) {
      EXPECT_LT(p[i - 1]["version"].get<long long>(), p[i]["version"].get<long long>());
    }
    EXPECT_EQ(p.back()["version"], last);
    EXPECT_TRUE(mentions(p.back()["diagnostics"], "Prt" + std::to_string(last)));
  }
}

TEST(LspResponsive, CancelledRequestGetsRequestCancelled) {
  Client c;
  c.start();
  json hover = {{"textDocument", {{"uri", kUri}}}, {"position", {{"line", 1}, {"character", 12}}}};
  c.open(kUri, text_of_version(1));
  ASSERT_TRUE(c.request("textDocument/hover", hover).contains("result"));  // id 2, answered
  post_and_run(
      c.server(),
      {request(7, "textDocument/hover", hover), notification("$/cancelRequest", {{"id", 7}}),
       request(8, "textDocument/hover", hover),
       request("x", "textDocument/documentSymbol", {{"textDocument", {{"uri", kUri}}}}),
       notification("$/cancelRequest", {{"id", "x"}}),
       // Of a request answered already, and of one never sent: nothing to do.
       notification("$/cancelRequest", {{"id", 2}}), notification("$/cancelRequest", {{"id", 99}}),
       request(9, "textDocument/hover", hover)});
  const json* r7 = response(c.received(), 7);
  ASSERT_NE(r7, nullptr);
  EXPECT_EQ((*r7)["error"]["code"], -32800);
  const json* rx = response(c.received(), "x");
  ASSERT_NE(rx, nullptr);
  EXPECT_EQ((*rx)["error"]["code"], -32800);
  for (long long id : {8, 9}) {
    const json* r = response(c.received(), id);
    ASSERT_NE(r, nullptr) << id;
    EXPECT_TRUE(r->contains("result")) << r->dump();
  }
  std::size_t answers = 0;
  for (const auto& m : c.received()) answers += m.contains("id") && !m.contains("method");
  EXPECT_EQ(answers, 6u);  // initialize, 2, 7, 8, x, 9: one each
}

TEST(LspResponsive, SyntaxRequestsDoNotWaitForTheAnalysis) {
  Client c;
  c.start();
  std::string text =
      "type Part;\nkind Arm;\noperator pick(a: Arm, p: Part) by a {\n  duration 1;\n}\n";
  post_and_run(c.server(),
               {open_message(text), change_message(text + "task build();\n", 2),
                request(1, "textDocument/documentSymbol", {{"textDocument", {{"uri", kUri}}}})});
  // The symbols of version 2 are answered before version 2 is analysed and published.
  std::size_t answer = 0, publish = 0;
  for (std::size_t i = 0; i < c.received().size(); ++i) {
    const json& m = c.received()[i];
    if (m.contains("id") && m["id"] == 1) answer = i;
    if (m.value("method", "") == "textDocument/publishDiagnostics") publish = i;
  }
  ASSERT_GT(answer, 0u);
  EXPECT_LT(answer, publish);
  const json& symbols = c.received()[answer]["result"];
  ASSERT_EQ(symbols.size(), 4u) << symbols.dump();
  EXPECT_EQ(symbols[3]["name"], "build");
  auto p = publishes(c.received(), kUri);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0]["version"], 2);

  // A request that needs the analysis gets the current one: the publish comes first.
  Client d;
  d.start();
  post_and_run(d.server(), {open_message(text), change_message(text + "task build();\n", 2),
                            request(1, "textDocument/hover",
                                    {{"textDocument", {{"uri", kUri}}},
                                     {"position", {{"line", 5}, {"character", 6}}}})});
  ASSERT_FALSE(d.received().empty());
  EXPECT_EQ(d.received().back()["id"], 1);
  EXPECT_TRUE(mentions(d.received().back()["result"], "build"));
  EXPECT_EQ(publishes(d.received(), kUri).size(), 1u);
}

// ---- Diagnostics written as text ----------------------------------------------------------

// A random edit of a valid domain: bytes deleted, inserted or replaced (quotes, backslashes,
// control characters, non-ASCII and invalid UTF-8 among them).
std::string mutate(std::string text, std::mt19937& rng) {
  static const std::vector<std::string> pieces = {
      "\"",     "\\", "\t",  "\x01", "é",    "😀", "\xff", "x",   ";",
      "}",      "{",  "(",   "not ", "pre ", " ", "\n",   "Prt", "import \"nowhere\";\n",
      "// c\n", "/*", "0.5", ":"};
  int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits && !text.empty(); ++e) {
    std::size_t at = rng() % text.size();
    switch (rng() % 3) {
      case 0:
        text.erase(at, 1 + rng() % 8);
        break;
      case 1:
        text.insert(at, pieces[rng() % pieces.size()]);
        break;
      default:
        text.replace(at, 1, pieces[rng() % pieces.size()]);
    }
  }
  return text;
}

const std::string kDomain = R"(domain cell;
import "std/assembly";
type Part;
/// A "quoted" doc comment.
predicate loose(p: Part);
operator fasten(a: Arm, p: Part) by a {
  pre loose(p) and holding(a, p);
  effect { not loose(p); }
  duration 2;
}
bn Check {
  node Ok: bool;
  node Seen: bool parents Ok;
}
cpt Check.Ok { probabilities { () => 0.9, 0.1; } }
)";

TEST(LspResponsive, DiagnosticsTextIsTheJsonDumped) {
  std::mt19937 rng(7);
  for (std::size_t n = 0; n < cases(300); ++n) {
    std::string text = n == 0 ? kDomain : mutate(kDomain, rng);
    std::vector<std::string> texts;
    coplan::lsp::ServerOptions with_text;
    with_text.send_text = [&](std::string t) { texts.push_back(std::move(t)); };
    Client a(with_text);
    Client b;
    a.start();
    b.start();
    a.open(kUri, text);
    b.open(kUri, text);
    auto expected = publishes(b.received(), kUri);
    ASSERT_EQ(expected.size(), 1u);
    ASSERT_EQ(texts.size(), 1u) << text;
    json message = {
        {"jsonrpc", "2.0"}, {"method", "textDocument/publishDiagnostics"}, {"params", expected[0]}};
    EXPECT_EQ(texts[0], message.dump(-1, ' ', false, json::error_handler_t::replace)) << text;
    EXPECT_TRUE(publishes(a.received(), kUri).empty());
  }
}

// ---- Rapid edits and garbage through the transport ----------------------------------------

std::string framed(const std::string& body) {
  return "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

// Reads `stream` with the transport on a thread of its own, as `coplan lsp` does, and runs.
void run_stream(Server& server, const std::string& stream) {
  std::istringstream in(stream);
  std::thread reader([&] {
    coplan::lsp::MessageReader r(in, coplan::lsp::InputStyle::Standard);
    while (auto f = r.next()) server.post(std::move(*f));
    server.end_of_input();
  });
  server.run();
  reader.join();
}

std::string garbage(std::mt19937& rng) {
  switch (rng() % 6) {
    case 0:
      return "Content-Length: 12x\r\n\r\n{}";
    case 1:
      return framed("{\"jsonrpc\":\"2.0\",\"method\":");  // not JSON
    case 2:
      return framed("[1,2,3]");
    case 3:
      return "Content-Length: -5\r\n\r\n";
    case 4: {
      std::string bytes;
      for (int i = 0, n = 1 + static_cast<int>(rng() % 40); i < n; ++i) {
        bytes += static_cast<char>(rng() % 256);
      }
      return bytes + "\r\n\r\n";
    }
    default:
      return framed(R"({"jsonrpc":"2.0","id":{"a":1},"method":"textDocument/hover","params":7})");
  }
}

// An edit of one byte somewhere in the text of a document of `lines` lines, as a range change.
json range_change(std::mt19937& rng, uint32_t lines, long long version) {
  json range = {{"start", {{"line", rng() % lines}, {"character", rng() % 30}}},
                {"end", {{"line", rng() % lines}, {"character", rng() % 30}}}};
  if (range["end"]["line"] < range["start"]["line"]) std::swap(range["start"], range["end"]);
  static const char* inserts[] = {"x", ";", "", "{", "}", "\n", "é"};
  return notification(
      "textDocument/didChange",
      {{"textDocument", {{"uri", kUri}, {"version", version}}},
       {"contentChanges", json::array({{{"range", range}, {"text", inserts[rng() % 7]}}})}});
}

void expect_still_answering(const std::vector<json>& received, long long last_version) {
  const json* r = response(received, "last");
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->contains("result"));
  auto p = publishes(received, kUri);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p.back()["version"], last_version);
  for (std::size_t i = 1; i < p.size(); ++i) {
    EXPECT_LT(p[i - 1]["version"].get<long long>(), p[i]["version"].get<long long>());
  }
}

std::string domain_of_lines(std::size_t bytes) {
  std::string text = "type Part;\nkind Arm;\n";
  for (int i = 0; text.size() < bytes; ++i) {
    std::string n = std::to_string(i);
    text += "predicate ready_" + n + "(p: Part);\noperator step_" + n +
            "(a: Arm, p: Part) by a {\n  pre ready_" + n + "(p);\n  duration 2;\n}\n";
  }
  return text;
}

TEST(LspResponsive, GarbageAndRapidEditsKeepTheServerAnswering) {
  std::mt19937 rng(99);
  std::string text = domain_of_lines(4 << 10);
  uint32_t lines = static_cast<uint32_t>(std::count(text.begin(), text.end(), '\n'));
  for (std::size_t n = 0; n < cases(200); ++n) {
    Client c;
    c.start();
    std::string stream = framed(open_message(text).dump());
    long long version = 1;
    for (int i = 0, k = 1 + static_cast<int>(rng() % 12); i < k; ++i) {
      if (rng() % 2) stream += garbage(rng);
      stream += framed(range_change(rng, lines, ++version).dump());
    }
    stream += framed(
        request("last", "textDocument/documentSymbol", {{"textDocument", {{"uri", kUri}}}}).dump());
    run_stream(c.server(), stream);
    expect_still_answering(c.received(), version);
  }
}

TEST(LspResponsive, RapidEditsOfATenMegabyteDocument) {
  std::mt19937 rng(10);
  std::string text = domain_of_lines(10 << 20);
  uint32_t lines = static_cast<uint32_t>(std::count(text.begin(), text.end(), '\n'));
  Client c;
  c.start();
  std::string stream = framed(open_message(text).dump());
  long long version = 1;
  for (int i = 0; i < 40; ++i) {
    if (i % 4 == 0) stream += garbage(rng);
    stream += framed(range_change(rng, lines, ++version).dump());
    if (i % 10 == 9) {
      stream += framed(
          request(i, "textDocument/documentSymbol", {{"textDocument", {{"uri", kUri}}}}).dump());
    }
  }
  stream += framed(
      request("last", "textDocument/hover",
              {{"textDocument", {{"uri", kUri}}}, {"position", {{"line", 2}, {"character", 12}}}})
          .dump());
  run_stream(c.server(), stream);
  expect_still_answering(c.received(), version);
  for (int i = 9; i < 40; i += 10) EXPECT_NE(response(c.received(), i), nullptr) << i;
}

}  // namespace lsp_responsive_test
