// Language server: lifecycle, JSON-RPC errors, framing and robustness against any input.
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "tools/lsp/client.hpp"
#include "tools/lsp/transport.hpp"

namespace lsp_protocol_test {

using coplan::lsp::Client;
using nlohmann::json;

int error_code(const json& response) {
  return response.at("error").at("code").get<int>();
}

TEST(LspLifecycle, InitializeReportsCapabilitiesAndServerInfo) {
  Client c;
  json r = c.start();
  ASSERT_TRUE(r.contains("result")) << r.dump();
  EXPECT_EQ(r["result"]["serverInfo"]["name"], "coplan");
  EXPECT_TRUE(r["result"]["serverInfo"]["version"].is_string());
  const json& caps = r["result"]["capabilities"];
  EXPECT_EQ(caps["textDocumentSync"]["change"], 2);
  EXPECT_TRUE(caps["hoverProvider"].get<bool>());
  EXPECT_TRUE(caps["renameProvider"]["prepareProvider"].get<bool>());
  EXPECT_TRUE(caps.contains("completionProvider"));
}

TEST(LspLifecycle, RequestsBeforeInitializeAreRefused) {
  Client c;
  json r = c.request("textDocument/hover", coplan::lsp::at("file:///x.task", 0, 0));
  EXPECT_EQ(error_code(r), -32002);
  c.open("file:///x.task", "type T;");  // ignored notification
  EXPECT_EQ(c.publish_count("file:///x.task"), 0u);
}

TEST(LspLifecycle, ShutdownThenExitEndsWithZero) {
  Client c;
  c.start();
  EXPECT_TRUE(c.request("shutdown").contains("result"));
  EXPECT_EQ(error_code(c.request("textDocument/hover", coplan::lsp::at("file:///x", 0, 0))),
            -32600);
  c.notify("exit");
  EXPECT_TRUE(c.server().exited());
  EXPECT_EQ(c.server().exit_code(), 0);
}

TEST(LspLifecycle, ExitWithoutShutdownEndsWithOne) {
  Client c;
  c.start();
  c.notify("exit");
  EXPECT_TRUE(c.server().exited());
  EXPECT_EQ(c.server().exit_code(), 1);
}

TEST(LspErrors, UnknownRequestIsMethodNotFound) {
  Client c;
  c.start();
  EXPECT_EQ(error_code(c.request("textDocument/noSuchThing")), -32601);
}

TEST(LspErrors, UnknownNotificationIsIgnored) {
  Client c;
  c.start();
  std::size_t before = c.received().size();
  c.notify("$/cancelRequest", {{"id", 3}});
  c.notify("workspace/didChangeConfiguration", {{"settings", nullptr}});
  EXPECT_EQ(c.received().size(), before);
}

TEST(LspErrors, MalformedJsonIsParseErrorAndTheServerKeepsGoing) {
  Client c;
  c.start();
  c.send_raw("{\"jsonrpc\": \"2.0\", \"id\": 4, \"method\": ");
  ASSERT_FALSE(c.received().empty());
  EXPECT_EQ(error_code(c.received().back()), -32700);
  EXPECT_TRUE(c.received().back()["id"].is_null());
  EXPECT_EQ(error_code(c.request("textDocument/noSuchThing")), -32601);
}

TEST(LspErrors, InvalidParamsAreReported) {
  Client c;
  c.start();
  EXPECT_EQ(error_code(c.request("textDocument/hover", {{"textDocument", 5}})), -32602);
  EXPECT_EQ(error_code(c.request("textDocument/definition", json::array())), -32602);
  EXPECT_EQ(error_code(c.request("initialize", json::object())), -32600);  // twice
}

TEST(LspErrors, NonRequestsAreInvalidRequests) {
  Client c;
  c.start();
  c.send_raw("[1, 2, 3]");
  EXPECT_EQ(error_code(c.received().back()), -32600);
  std::size_t before = c.received().size();
  c.send_raw(R"({"jsonrpc": "2.0", "id": 99, "result": null})");  // a response: ignored
  EXPECT_EQ(c.received().size(), before);
}

std::optional<std::string> next_body(coplan::lsp::MessageReader& reader) {
  auto frame = reader.next();
  if (!frame) return std::nullopt;
  EXPECT_EQ(frame->kind, coplan::lsp::Frame::Kind::message) << frame->problem;
  return frame->body;
}

TEST(LspTransport, ReadsContentLengthFramedMessages) {
  std::istringstream in(
      "Content-Length: 2\r\n\r\n{}Content-Type: x\r\ncontent-length: 4\r\n\r\nnull");
  coplan::lsp::MessageReader reader(in, coplan::lsp::InputStyle::Standard);
  EXPECT_EQ(next_body(reader).value(), "{}");
  EXPECT_EQ(next_body(reader).value(), "null");
  EXPECT_FALSE(reader.next().has_value());
}

TEST(LspTransport, BadHeaderIsReportedAndTheNextMessageRead) {
  std::istringstream in("Content-Length: abc\r\n\r\n{}Content-Length: 4\r\n\r\nnull");
  coplan::lsp::MessageReader reader(in, coplan::lsp::InputStyle::Standard);
  auto bad = reader.next();
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->kind, coplan::lsp::Frame::Kind::bad_header);
  EXPECT_NE(bad->problem.find("Content-Length 'abc' is not a number of bytes"), std::string::npos)
      << bad->problem;
  EXPECT_EQ(next_body(reader).value(), "null");
  EXPECT_FALSE(reader.next().has_value());
}

TEST(LspTransport, ReadsDelimitedMessages) {
  std::istringstream in("# comment\n{\"a\":\n1}\n---\n\n---\n[2]\n");
  coplan::lsp::MessageReader reader(in, coplan::lsp::InputStyle::Delimited);
  EXPECT_EQ(json::parse(next_body(reader).value()), json({{"a", 1}}));
  EXPECT_EQ(json::parse(next_body(reader).value()), json::array({2}));
  EXPECT_FALSE(reader.next().has_value());
}

TEST(LspTransport, WritesBothStyles) {
  std::ostringstream a, b;
  coplan::lsp::write_message(a, "{}", coplan::lsp::InputStyle::Standard);
  coplan::lsp::write_message(b, "{}", coplan::lsp::InputStyle::Delimited);
  EXPECT_EQ(a.str(), "Content-Length: 2\r\n\r\n{}");
  EXPECT_EQ(b.str(), "{}\n---\n");
}

// Random messages: every request gets exactly one answer and nothing escapes handle().
json random_value(std::mt19937& rng, int depth) {
  switch (rng() % (depth > 2 ? 4 : 6)) {
    case 0:
      return nullptr;
    case 1:
      return static_cast<int>(rng() % 200) - 100;
    case 2:
      return std::string(rng() % 5, static_cast<char>('a' + rng() % 26));
    case 3:
      return rng() % 2 == 0;
    case 4: {
      json a = json::array();
      for (int i = 0, n = rng() % 4; i < n; ++i) a.push_back(random_value(rng, depth + 1));
      return a;
    }
    default: {
      static const char* keys[] = {"textDocument", "uri",   "position", "line", "character",
                                   "text",         "range", "start",    "end",  "newName"};
      json o = json::object();
      for (int i = 0, n = rng() % 5; i < n; ++i) o[keys[rng() % 10]] = random_value(rng, depth + 1);
      return o;
    }
  }
}

TEST(LspRobustness, RandomMessagesNeverCrashAndRequestsAreAnswered) {
  static const char* methods[] = {"textDocument/hover",
                                  "textDocument/definition",
                                  "textDocument/references",
                                  "textDocument/rename",
                                  "textDocument/prepareRename",
                                  "textDocument/completion",
                                  "textDocument/formatting",
                                  "textDocument/documentSymbol",
                                  "textDocument/didOpen",
                                  "textDocument/didChange",
                                  "textDocument/didClose",
                                  "textDocument/codeAction",
                                  "textDocument/documentHighlight"};
  std::mt19937 rng(42);
  Client c;
  c.start();
  c.open("file:///r.task", "type T;\npredicate p(x: T);\n");
  for (int i = 0; i < 3000; ++i) {
    json m = {{"jsonrpc", "2.0"}, {"method", methods[rng() % 13]}};
    m["params"] = random_value(rng, 0);
    if (rng() % 3 == 0 && m["params"].is_object())
      m["params"]["textDocument"] = {{"uri", "file:///r.task"}};
    bool is_request = rng() % 2 == 0;
    if (is_request) m["id"] = i;
    std::size_t before = c.received().size();
    ASSERT_NO_THROW(c.server().handle(m)) << m.dump();
    if (!is_request) continue;
    int answers = 0;
    for (std::size_t k = before; k < c.received().size(); ++k) {
      answers += c.received()[k].value("id", json()) == json(i) ? 1 : 0;
    }
    ASSERT_EQ(answers, 1) << m.dump();
  }
  std::string garbage;
  for (int i = 0; i < 200; ++i) {
    garbage.assign(rng() % 64, '\0');
    for (auto& ch : garbage) ch = static_cast<char>(rng() % 256);
    ASSERT_NO_THROW(c.send_raw(garbage));
  }
  EXPECT_TRUE(c.request("shutdown").contains("result"));
}

TEST(LspRobustness, HalfTypedFilesGetAnswers) {
  Client c;
  c.start();
  std::string text = "operator get(a: Arm, p: Part) by a {\n  pre loose(p) and\n";
  for (std::size_t n = 0; n <= text.size(); ++n) {
    c.change_full("file:///h.task", text.substr(0, n), 1);  // never opened: ignored
    c.open("file:///h.task", text.substr(0, n), static_cast<long long>(n));
    for (uint32_t ch = 0; ch < 12; ch += 3) {
      for (const char* m : {"textDocument/hover", "textDocument/completion",
                            "textDocument/definition", "textDocument/documentSymbol"}) {
        json r = c.request(m, coplan::lsp::at("file:///h.task", 1, ch));
        ASSERT_TRUE(r.contains("result")) << m << " " << r.dump();
      }
    }
  }
}

TEST(LspRobustness, HugeAndDeeplyNestedFilesAreAnswered) {
  Client c;
  c.start();
  std::string deep = "type T;\npredicate p(x: T);\noperator o(x: T) by x {\n  pre " +
                     std::string(200000, '(') + "p(x)" + std::string(200000, ')') + ";\n}\n";
  c.open("file:///deep.task", deep);
  json d = c.diagnostics("file:///deep.task");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0]["code"], "E0001");
  std::string huge;
  std::mt19937 rng(7);
  const std::string alphabet = "ab(){};:,. \n=/\"*";
  for (int i = 0; i < 1'000'000; ++i) huge += alphabet[rng() % alphabet.size()];
  c.open("file:///huge.task", huge);
  EXPECT_TRUE(c.diagnostics("file:///huge.task").is_array());
  json r = c.request("textDocument/completion", coplan::lsp::at("file:///huge.task", 100, 3));
  EXPECT_TRUE(r.contains("result"));
}

TEST(LspRobustness, RequestsForUnknownDocumentsGiveEmptyResults) {
  Client c;
  c.start();
  auto pos = coplan::lsp::at("file:///never.task", 0, 0);
  EXPECT_TRUE(c.request("textDocument/hover", pos)["result"].is_null());
  EXPECT_TRUE(c.request("textDocument/definition", pos)["result"].is_null());
  EXPECT_EQ(c.request("textDocument/references", pos)["result"], json::array());
  EXPECT_EQ(c.request("textDocument/documentSymbol", pos)["result"], json::array());
  EXPECT_EQ(c.request("textDocument/formatting", pos)["result"], json::array());
  c.close("file:///never.task");
}

}  // namespace lsp_protocol_test
