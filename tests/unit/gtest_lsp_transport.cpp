// Language server transport against a hostile client: bad headers, lying and huge lengths,
// oversized bodies and invalid JSON never make the server deaf, and memory stays bounded.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <sstream>

#include "tests/support/cli_fixture.hpp"
#include "tests/support/sanitizers.hpp"
#include "tools/lsp/client.hpp"
#include "tools/lsp/server.hpp"
#include "tools/lsp/transport.hpp"

namespace lsp_transport_test {

using coplan::lsp::Frame;
using coplan::lsp::InputStyle;
using coplan::lsp::MessageReader;
using nlohmann::json;
namespace fs = std::filesystem;

std::string framed(const std::string& body) {
  return "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

std::string request(long long id, const std::string& method = "textDocument/noSuchThing") {
  return json{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", json::object()}}
      .dump();
}

std::vector<Frame> frames(const std::string& stream, std::size_t limit = 1 << 16,
                          InputStyle style = InputStyle::Standard) {
  std::istringstream in(stream);
  MessageReader reader(in, style, limit);
  std::vector<Frame> out;
  while (auto f = reader.next()) out.push_back(std::move(*f));
  return out;
}

std::vector<std::string> bodies(const std::vector<Frame>& fs) {
  std::vector<std::string> out;
  for (const auto& f : fs) {
    if (f.kind == Frame::Kind::message) out.push_back(f.body);
  }
  return out;
}

std::size_t count(const std::vector<Frame>& fs, Frame::Kind kind) {
  std::size_t n = 0;
  for (const auto& f : fs) n += f.kind == kind ? 1 : 0;
  return n;
}

TEST(LspTransportHostile, ABadLengthDoesNotSwallowTheMessagesAfterIt) {
  std::string body = request(1);
  auto fs = frames("Content-Length: 12x\r\n\r\n" + body + framed(request(2)) + framed(request(3)) +
                   framed(request(4)));
  ASSERT_EQ(fs.size(), 4u);
  EXPECT_EQ(fs[0].kind, Frame::Kind::bad_header);
  EXPECT_NE(fs[0].problem.find("Content-Length '12x' is not a number of bytes"), std::string::npos);
  EXPECT_EQ(bodies(fs), (std::vector<std::string>{request(2), request(3), request(4)}));
}

TEST(LspTransportHostile, AHeaderBlockWithoutLengthIsSkipped) {
  auto fs =
      frames("Content-Type: application/vscode-jsonrpc\r\n\r\n" + request(1) + framed(request(2)));
  ASSERT_EQ(fs.size(), 2u);
  EXPECT_EQ(fs[0].kind, Frame::Kind::bad_header);
  EXPECT_NE(fs[0].problem.find("without Content-Length"), std::string::npos);
  EXPECT_EQ(bodies(fs), std::vector<std::string>{request(2)});
}

TEST(LspTransportHostile, HeaderCaseSpacingAndBlankLinesAreAccepted) {
  auto fs = frames("\r\n\r\ncontent-length:   2  \r\nContent-Type: x; charset=utf-8\r\n\r\n{}" +
                   std::string("CONTENT-LENGTH: 2\n\n[]"));
  EXPECT_EQ(bodies(fs), (std::vector<std::string>{"{}", "[]"}));
  EXPECT_EQ(fs.size(), 2u);
}

TEST(LspTransportHostile, AGluedBodyIsScannedForTheNextHeader) {
  // A length that is too short leaves the rest of the body where a header should be.
  std::string body = request(1);
  auto fs = frames("Content-Length: 5\r\n\r\n" + body + framed(request(2)));
  ASSERT_EQ(fs.size(), 3u);
  EXPECT_EQ(fs[0].body, body.substr(0, 5));
  EXPECT_EQ(fs[1].kind, Frame::Kind::bad_header);
  EXPECT_EQ(fs[2].body, request(2));
  // Garbage that looks like a header field still gives the following message back.
  fs = frames("id:5}" + framed(request(3)));
  EXPECT_EQ(bodies(fs), std::vector<std::string>{request(3)});
}

TEST(LspTransportHostile, BadFieldsAndOverlongBlocksAreBadHeaders) {
  const std::vector<std::string> cases = {"Content-Length: -5\r\n\r\n",
                                          "Content-Length: \r\n\r\n",
                                          "Content-Length: 99999999999999999999999\r\n\r\n",
                                          "Content-Length: 2\r\nContent-Length: 3\r\n\r\n",
                                          "no colon here\r\n\r\n",
                                          "Content-Type: a\r\n{garbage: 1}\r\n\r\n",
                                          "X-Long: " + std::string(20000, 'a') + "\r\n\r\n"};
  for (const std::string& bad : cases) {
    auto fs = frames(bad + framed(request(9)));
    ASSERT_GE(fs.size(), 2u) << bad.substr(0, 60);
    EXPECT_EQ(fs[0].kind, Frame::Kind::bad_header) << bad.substr(0, 60);
    EXPECT_EQ(bodies(fs), std::vector<std::string>{request(9)}) << bad.substr(0, 60);
  }
}

TEST(LspTransportHostile, AnOversizedBodyIsDiscardedAndItsIdKept) {
  std::string big = json{{"jsonrpc", "2.0"},
                         {"id", 77},
                         {"method", "textDocument/hover"},
                         {"params", {{"pad", std::string(200000, 'p')}}}}
                        .dump();
  auto fs = frames(framed(big) + framed(request(2)), 4096);
  ASSERT_EQ(fs.size(), 2u);
  EXPECT_EQ(fs[0].kind, Frame::Kind::too_large);
  EXPECT_EQ(fs[0].id, json(77));
  EXPECT_EQ(fs[0].method, "textDocument/hover");
  EXPECT_TRUE(fs[0].body.empty());
  EXPECT_NE(fs[0].problem.find("over the limit of 4096 bytes"), std::string::npos);
  EXPECT_EQ(fs[1].body, request(2));
  // A notification (no id) and an id after a long params object: nothing to answer.
  std::string late = R"({"jsonrpc":"2.0","params":{"text":")" + std::string(100000, 'x') +
                     R"("},"id":5,"method":"m"})";
  fs = frames(framed(late), 4096);
  ASSERT_EQ(fs.size(), 1u);
  EXPECT_TRUE(fs[0].id.is_null());
}

TEST(LspTransportHostile, DelimitedBodiesAreBoundedToo) {
  auto fs = frames(
      R"({"id": "big", "x": ")" + std::string(10000, 'a') + "\"}\n---\n" + request(1) + "\n---\n",
      1000, InputStyle::Delimited);
  ASSERT_EQ(fs.size(), 2u);
  EXPECT_EQ(fs[0].kind, Frame::Kind::too_large);
  EXPECT_EQ(fs[0].id, json("big"));
  EXPECT_EQ(json::parse(fs[1].body), json::parse(request(1)));
}

TEST(LspTransportHostile, HeadScanFindsTopLevelKeysOnly) {
  Frame f;
  coplan::lsp::scan_message_head(R"({"params":{"id":3},"id":"x","method":"m","res)", f);
  EXPECT_EQ(f.id, json("x"));
  EXPECT_EQ(f.method, "m");
  EXPECT_FALSE(f.response);
  Frame r;
  coplan::lsp::scan_message_head(R"({"jsonrpc":"2.0","id":4,"result":{"a":)", r);
  EXPECT_TRUE(r.response);
  Frame b;
  coplan::lsp::scan_message_head(R"({"id":{"x":1},"id2":true})", b);
  EXPECT_TRUE(b.id.is_null());
}

// ---- Memory: a declared length is never allocated before its bytes arrive -------------------

// Runs `body` in a child process whose address space may grow by `headroom` bytes at most;
// returns the child's exit status (0: it stayed within).
int with_memory_limit(std::size_t headroom, const std::function<int()>& body) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  (void)headroom;
  return body();  // the sanitizers reserve terabytes of address space
#else
  std::size_t vm_kb = 0;
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmSize:", 0) == 0) vm_kb = std::stoull(line.substr(7));
  }
  pid_t pid = ::fork();
  if (pid == 0) {
    rlimit limit{};
    limit.rlim_cur = limit.rlim_max = vm_kb * 1024 + headroom;
    ::setrlimit(RLIMIT_AS, &limit);
    int code = 1;
    try {
      code = body();
    } catch (...) {
      code = 3;  // std::bad_alloc: the limit was hit
    }
    ::_exit(code);
  }
  int raw = 0;
  ::waitpid(pid, &raw, 0);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : 4;
#endif
}

TEST(LspTransportHostile, AHugeDeclaredLengthAllocatesNothingUpFront) {
  int code = with_memory_limit(std::size_t{192} << 20, [] {
    // A limit far above the declared length: only the bytes that really come are stored.
    std::istringstream in("Content-Length: 1073741823\r\n\r\n{\"jsonrpc\":\"2.0\"}");
    MessageReader reader(in, InputStyle::Standard, std::size_t{2} << 30);
    return reader.next().has_value() ? 2 : 0;  // the input ends inside the body
  });
  EXPECT_EQ(code, 0);
  code = with_memory_limit(std::size_t{192} << 20, [] {
    // Over the limit: 256 MiB really sent are read and thrown away in chunks.
    struct Endless : std::streambuf {
      std::size_t left = (std::size_t{256} << 20) + 100;
      char chunk[1 << 16];
      int_type underflow() override {
        if (left == 0) return traits_type::eof();
        std::size_t n = std::min(left, sizeof chunk);
        std::memset(chunk, 'a', n);
        left -= n;
        setg(chunk, chunk, chunk + n);
        return traits_type::to_int_type(chunk[0]);
      }
    } endless;
    std::string header = "Content-Length: " + std::to_string(std::size_t{256} << 20) + "\r\n\r\n";
    std::istringstream head(header);  // the header, then the endless stream
    struct Joined : std::streambuf {
      std::streambuf* a;
      std::streambuf* b;
      int_type underflow() override {
        int_type c = a->sgetc();
        if (!traits_type::eq_int_type(c, traits_type::eof())) return c;
        return b->sgetc();
      }
      int_type uflow() override {
        int_type c = a->sbumpc();
        if (!traits_type::eq_int_type(c, traits_type::eof())) return c;
        return b->sbumpc();
      }
      std::streamsize xsgetn(char* s, std::streamsize n) override {
        std::streamsize got = a->sgetn(s, n);
        return got + (got < n ? b->sgetn(s + got, n - got) : 0);
      }
    } joined;
    joined.a = head.rdbuf();
    joined.b = &endless;
    std::istream in(&joined);
    MessageReader reader(in, InputStyle::Standard, std::size_t{64} << 20);
    auto f = reader.next();
    return f && f->kind == Frame::Kind::too_large ? 0 : 2;
  });
  EXPECT_EQ(code, 0);
}

// ---- The server behind the reader -------------------------------------------------------------

struct Session {
  std::vector<json> out;
  coplan::lsp::Server server{[this](const json& m) { out.push_back(m); }};

  void feed(const std::string& stream, std::size_t limit) {
    std::istringstream in(stream);
    MessageReader reader(in, InputStyle::Standard, limit);
    while (auto f = reader.next()) {
      EXPECT_LE(f->body.size(), limit);
      server.handle(*f);
    }
  }
  std::size_t answers(const json& id) const {
    std::size_t n = 0;
    for (const auto& m : out) n += m.contains("id") && m["id"] == id ? 1 : 0;
    return n;
  }
  std::size_t logs() const {
    std::size_t n = 0;
    for (const auto& m : out) n += m.value("method", "") == "window/logMessage" ? 1 : 0;
    return n;
  }
};

std::string initialize() {
  return framed(R"({"jsonrpc":"2.0","id":0,"method":"initialize","params":{"capabilities":{}}})") +
         framed(R"({"jsonrpc":"2.0","method":"initialized","params":{}})");
}

TEST(LspTransportHostile, TheServerAnswersBadFramesAndKeepsServing) {
  Session s;
  std::string big = R"({"jsonrpc":"2.0","id":"big","method":"textDocument/hover","params":")" +
                    std::string(10000, 'x') + "\"}";
  s.feed(initialize() + "Content-Length: 12x\r\n\r\n" + request(1) + framed(big) +
             framed("{not json") + framed("[1,2]") + framed(R"({"jsonrpc":"2.0","id":6})") +
             framed(request(2)) + framed(request(3)) + framed(request(4)),
         4096);
  for (long long id : {2, 3, 4}) EXPECT_EQ(s.answers(id), 1u) << id;
  EXPECT_EQ(s.answers("big"), 1u);
  EXPECT_EQ(s.answers(6), 1u);
  int parse_errors = 0, invalid = 0;
  for (const auto& m : s.out) {
    if (!m.contains("error")) continue;
    int code = m["error"]["code"];
    parse_errors += code == -32700 ? 1 : 0;
    invalid += code == -32600 ? 1 : 0;
  }
  EXPECT_EQ(parse_errors, 2);  // the bad header and "{not json"
  EXPECT_EQ(invalid, 3);       // the big request, the batch and the message without a method
  EXPECT_EQ(s.logs(), 2u);     // the bad header and the big request
}

TEST(LspTransportHostile, DeeplyNestedBodiesAreRefusedWithoutRecursing) {
  coplan::lsp::Client c;
  c.start();
  std::string deep = std::string(100000, '[') + std::string(100000, ']');
  c.send_raw(R"({"jsonrpc":"2.0","id":1,"method":"textDocument/hover","params":)" + deep + "}");
  ASSERT_FALSE(c.received().empty());
  EXPECT_EQ(c.received().back()["id"], 1);
  EXPECT_EQ(c.received().back()["error"]["code"], -32600);
  c.send_raw(R"({"jsonrpc":"2.0","method":"textDocument/didOpen","params":)" + deep + "}");
  EXPECT_EQ(c.received().back()["method"], "window/logMessage");
  // Brackets inside strings do not count.
  std::string text = std::string(5000, '[');
  c.open("file:///brackets.task", "// " + text + "\n");
  EXPECT_TRUE(c.diagnostics("file:///brackets.task").is_array());
  EXPECT_EQ(c.request("textDocument/noSuch")["error"]["code"], -32601);
}

TEST(LspTransportHostile, RandomStreamsOfGarbageNeverLoseAValidRequest) {
  std::mt19937 rng(20261217);
  const std::size_t limit = 2048;
  auto junk = [&](std::size_t n,
                  const std::string& alphabet = "{}[]\":,abc xyz0123456789\r\n\t\\-") {
    std::string s;
    for (std::size_t i = 0; i < n; ++i) s += alphabet[rng() % alphabet.size()];
    return s;
  };
  for (int round = 0; round < 300; ++round) {
    Session s;
    std::string stream = initialize();
    std::vector<long long> valid;
    int garbage = 0;
    for (int i = 1; i <= 12; ++i) {
      switch (rng() % 10) {
        case 0:
          stream +=
              "Content-Length: " + junk(1 + rng() % 6, "0123456789") + "x\r\n\r\n" + request(-i);
          break;
        case 1:  // a header block without Content-Length, then a body
          stream += "Content-Type: " + junk(rng() % 10) + "\r\n\r\n" + request(-i);
          break;
        case 2:  // garbage lines
          stream += junk(1 + rng() % 200) + "\r\n\r\n";
          break;
        case 3:  // a body over the limit, with an id
          stream += framed(R"({"jsonrpc":"2.0","id":)" + std::to_string(-i) +
                           R"(,"method":"m","params":")" + std::string(limit + rng() % 5000, 'p') +
                           "\"}");
          break;
        case 4:  // invalid JSON
          stream += framed("{" + junk(rng() % 40));
          break;
        case 6:  // nested too deep
          stream +=
              framed(R"({"jsonrpc":"2.0","id":)" + std::to_string(-i) +
                     R"(,"method":"m","params":)" + std::string(600 + rng() % 2000, '[') + "]}");
          break;
        case 5:  // a length shorter than the body
        {
          std::string body = request(-i);
          stream += "Content-Length: " + std::to_string(rng() % body.size()) + "\r\n\r\n" + body;
        } break;
        default:
          stream += framed(request(i, rng() % 2 ? "textDocument/hover" : "textDocument/noSuch"));
          valid.push_back(i);
          continue;
      }
      ++garbage;
    }
    stream += framed(request(1000));
    valid.push_back(1000);
    s.feed(stream, limit);
    for (long long id : valid) {
      ASSERT_EQ(s.answers(id), 1u) << "round " << round << " id " << id << "\n"
                                   << stream.substr(0, 3000);
    }
    std::size_t errors = 0;
    for (const auto& m : s.out) errors += m.contains("error") || m.contains("method") ? 1 : 0;
    ASSERT_GE(errors, static_cast<std::size_t>(garbage)) << "round " << round;
  }
}

// ---- Imports of files that are not regular files --------------------------------------------

class LspHostileFiles : public coplan::testing_cli::CliTest {};

TEST_F(LspHostileFiles, ADocumentImportingDevicesAndFifosIsAnsweredAtOnce) {
  fs::create_symlink("/dev/zero", dir_ / "zero.task");
  ASSERT_EQ(::mkfifo((dir_ / "pipe.task").c_str(), 0600), 0);
  coplan::lsp::Client c;
  c.start();
  std::string uri = "file://" + (dir_ / "main.task").string();
  auto start = std::chrono::steady_clock::now();
  c.open(uri, "import \"zero\";\nimport \"pipe\";\ntype T;\n");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  json d = json::array();
  for (const auto& x : c.diagnostics(uri)) {
    if (x["code"] == "E0002") d.push_back(x);
  }
  ASSERT_EQ(d.size(), 2u) << c.diagnostics(uri).dump();
  EXPECT_EQ(d[0]["code"], "E0002");
  EXPECT_EQ(d[0]["range"]["start"]["line"], 0);
  EXPECT_NE(d[0]["message"].get<std::string>().find("character device"), std::string::npos);
  EXPECT_EQ(d[1]["code"], "E0002");
  EXPECT_NE(d[1]["message"].get<std::string>().find("FIFO"), std::string::npos);
  EXPECT_TRUE(c.request("textDocument/hover", coplan::lsp::at(uri, 2, 5)).contains("result"));
}

// ---- `coplan lsp` over its standard input --------------------------------------------------

TEST_F(LspHostileFiles, TheServerProcessSurvivesAHostileClient) {
  std::string in = initialize() + "Content-Length: 12x\r\n\r\n" + request(1) + framed(request(3)) +
                   "Content-Type: x\r\n\r\n" + request(2) + framed(request(4)) + framed("{oops") +
                   framed(request(5));
  in += framed(R"({"jsonrpc":"2.0","id":6,"method":"shutdown"})") +
        framed(R"({"jsonrpc":"2.0","method":"exit"})");
  auto r = coplan("lsp", in);
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream out(r.out);
  MessageReader reader(out, InputStyle::Standard);
  std::map<long long, int> answered;
  int parse_errors = 0, logs = 0;
  while (auto f = reader.next()) {
    ASSERT_EQ(f->kind, Frame::Kind::message);
    json m = json::parse(f->body);
    if (m.value("method", "") == "window/logMessage") ++logs;
    if (m.contains("id") && m["id"].is_number()) ++answered[m["id"].get<long long>()];
    if (m.contains("error") && m["error"]["code"] == -32700) ++parse_errors;
  }
  for (long long id : {0, 3, 4, 5, 6}) EXPECT_EQ(answered[id], 1) << id;
  EXPECT_EQ(parse_errors, 3);  // two bad header blocks and "{oops"
  EXPECT_EQ(logs, 2);
  EXPECT_NE(r.err.find("not a number of bytes"), std::string::npos) << r.err;
}

TEST_F(LspHostileFiles, AHugeContentLengthDoesNotAllocateIt) {
  coplan::testing_cli::spit(dir_ / "in",
                            initialize() + "Content-Length: 1073741823\r\n\r\n" + request(1));
  // At most 1 GiB of address space; under a sanitizer (which maps its shadow memory up front) the
  // same bound is its allocator's largest allocation.
  const std::string bound = coplan::testing_support::kReservesAddressSpace
                                ? "ASAN_OPTIONS=max_allocation_size_mb=1024 "
                                  "TSAN_OPTIONS=max_allocation_size_mb=1024 "
                                : "ulimit -v 1048576; ";
  std::string cmd = bound + "timeout 60 " + std::string(COPLAN_BINARY) + " lsp < " +
                    (dir_ / "in").string() + " > " + (dir_ / "out").string() + " 2> " +
                    (dir_ / "err").string();
  int raw = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 1) << coplan::testing_cli::slurp(dir_ / "err");  // no shutdown
  EXPECT_EQ(coplan::testing_cli::slurp(dir_ / "err"), "");
}

}  // namespace lsp_transport_test
