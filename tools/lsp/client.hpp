// An in-process client of the server, for tests and benchmarks: sends messages straight to
// Server::handle and keeps what the server sends back.
#pragma once

#include <string>
#include <vector>

#include "tools/lsp/server.hpp"

namespace coplan::lsp {

class Client {
 public:
  explicit Client(ServerOptions options = {});

  // Sends a request and returns the whole response message (with "result" or "error").
  nlohmann::json request(const std::string& method,
                         nlohmann::json params = nlohmann::json::object());
  void notify(const std::string& method, nlohmann::json params = nlohmann::json::object());
  void send_raw(const std::string& body);
  // initialize + initialized.
  nlohmann::json start();

  void open(const std::string& uri, const std::string& text, long long version = 1);
  void change_full(const std::string& uri, const std::string& text, long long version);
  void change_range(const std::string& uri, uint32_t line, uint32_t from, uint32_t line_end,
                    uint32_t to, const std::string& text, long long version);
  void close(const std::string& uri);

  // The diagnostics of the last publishDiagnostics for the URI (null when none was sent).
  nlohmann::json diagnostics(const std::string& uri) const;
  std::size_t publish_count(const std::string& uri) const;

  std::vector<nlohmann::json>& received() { return received_; }
  Server& server() { return server_; }

 private:
  std::vector<nlohmann::json> received_;
  Server server_;
  long long next_id_ = 1;
};

// Text document position params.
nlohmann::json at(const std::string& uri, uint32_t line, uint32_t character);

}  // namespace coplan::lsp
