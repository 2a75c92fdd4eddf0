// `coplan lsp`: the language server over stdio.
#include <iostream>
#include <memory>
#include <mutex>
#include <thread>

#include "tools/coplan/command.hpp"
#include "tools/coplan/options.hpp"
#include "tools/lsp/server.hpp"
#include "tools/lsp/transport.hpp"

namespace coplan::cli {

namespace {

constexpr std::string_view kUsage =
    "coplan lsp [--input-style=standard|delimited] [--index=background|sync]";

int run_lsp(Args args);
const Command kLsp{"lsp", "", kUsage, nullptr};

int run_lsp(Args args) {
  OptionParser opts(args);
  std::string style_name = opts.value("--input-style").value_or("standard");
  std::string index = opts.value("--index").value_or("background");
  auto rest = opts.positional();
  if (!opts.error().empty()) return usage_error(kLsp, opts.error());
  if (!rest.empty()) return usage_error(kLsp, "unexpected argument '" + rest.front() + "'");
  if (style_name != "standard" && style_name != "delimited") {
    return usage_error(kLsp, "unknown input style '" + style_name + "'");
  }
  if (index != "background" && index != "sync") {
    return usage_error(kLsp, "unknown index mode '" + index + "' (background or sync)");
  }
  auto style = style_name == "delimited" ? lsp::InputStyle::Delimited : lsp::InputStyle::Standard;
  std::ios::sync_with_stdio(false);
  lsp::ServerOptions options;
  options.log = [](const std::string& text) { std::cerr << "coplan lsp: " << text << "\n"; };
  // Invalid UTF-8 in a document must not stop the output: such bytes are replaced.
  auto replace = nlohmann::json::error_handler_t::replace;
  // The indexing thread writes its progress notifications between the server's messages.
  // Static: the reader thread holds the server, and with it these writers, beyond this call.
  static std::mutex out_mutex;
  auto write = [style, replace](const nlohmann::json& message) {
    int indent = style == lsp::InputStyle::Delimited ? 2 : -1;
    std::string text = message.dump(indent, ' ', false, replace);
    std::lock_guard<std::mutex> lock(out_mutex);
    lsp::write_message(std::cout, text, style);
  };
  options.index_in_background = index == "background";
  options.background_send = write;
  if (style == lsp::InputStyle::Standard) {
    options.send_text = [style](std::string text) {
      std::lock_guard<std::mutex> lock(out_mutex);
      lsp::write_message(std::cout, text, style);
    };
  }
  // Held by the reader thread too, which may still be blocked reading when `exit` comes.
  auto server = std::make_shared<lsp::Server>(write, options);
  if (style == lsp::InputStyle::Delimited) {
    // The test mode: each message is handled completely before the next is read, so that a
    // transcript's output is the same on every run.
    lsp::MessageReader reader(std::cin, style);
    while (!server->exited()) {
      auto frame = reader.next();
      if (!frame) break;
      server->handle(*frame);
    }
    return server->exit_code();
  }
  // A reader thread posts what arrives while the server works, so that a burst of changes is
  // analysed once and a cancellation reaches the request it names before it is answered.
  std::thread([server] {
    lsp::MessageReader reader(std::cin, lsp::InputStyle::Standard);
    while (auto frame = reader.next()) server->post(std::move(*frame));
    server->end_of_input();
  }).detach();
  server->run();
  server->stop();  // the reader thread may still be blocked on the input: it only posts
  std::cout.flush();
  return server->exit_code();
}

COPLAN_COMMAND("lsp", "run the language server (LSP over stdio)", kUsage, run_lsp);

}  // namespace
}  // namespace coplan::cli
