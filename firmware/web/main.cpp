// rispa-web: the live view of rispad in a browser. Subscribes on rispad's command socket (feed.hpp),
// keeps the history server-side (history.hpp) and serves one page with Server-Sent Events. Control
// actions are forwarded to rispad and need the token (access.hpp). Not real-time, unprivileged.

#include <httplib.h>
#include <pthread.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <set>
#include <string>
#include <thread>

#include "access.hpp"
#include "feed.hpp"
#include "history.hpp"
#include "rispa/service/command_client.hpp"

namespace {

const char* const kPage =
#include "page.inc"
    ;

constexpr const char* kTokenHeader = "X-Rispa-Token";

struct Options {
  std::string socket_path = "/run/rispa/rispad.sock";
  std::string listen = "127.0.0.1:8080";
  std::string token_file = "/etc/rispa/web.token";
  double rate_hz = 10.0;
  double history_s = 900.0;
};

void send_json(httplib::Response& response, const nlohmann::json& body, int status = 200) {
  response.status = status;
  response.set_content(body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                       "application/json");
}

nlohmann::json view_json(const rispa::web::History::View& view) {
  return {{"connected", view.connected}, {"hcs", view.hcs},           {"status", view.status},
          {"samples", view.samples},     {"last_seq", view.last_seq}, {"version", view.version}};
}

// What the page may ask rispad to do; anything else is refused here, before rispad sees it.
bool allowed_command(const nlohmann::json& request) {
  static const std::set<std::string> commands{"arm", "disarm", "stop", "reset", "program", "protocol"};
  return request.is_object() && request.contains("cmd") && request["cmd"].is_string() &&
         commands.contains(request["cmd"].get<std::string>());
}

class Web {
 public:
  Web(const Options& options, std::string token)
      : options_(options),
        token_(std::move(token)),
        history_(options.history_s, options.rate_hz),
        feed_(options.socket_path, options.rate_hz, history_) {}

  void routes(httplib::Server& server) {
    server.Get("/", [](const httplib::Request&, httplib::Response& response) {
      response.set_header("Content-Security-Policy",
                          "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
                          "connect-src 'self'; img-src 'self' blob:");
      response.set_header("X-Frame-Options", "DENY");
      response.set_content(kPage, "text/html; charset=utf-8");
    });
    server.Get("/api/history", [this](const httplib::Request& request, httplib::Response& response) {
      if (!readable(request, response)) return;
      send_json(response, view_json(history_.wait(0, 0, std::chrono::milliseconds(0))));
    });
    server.Get("/api/history.csv", [this](const httplib::Request& request, httplib::Response& response) {
      if (!readable(request, response)) return;
      response.set_header("Content-Disposition", "attachment; filename=\"rispa-history.csv\"");
      response.set_content(history_.csv(), "text/csv");
    });
    server.Get("/api/events", [this](const httplib::Request& request, httplib::Response& response) {
      if (!readable(request, response)) return;
      uint64_t after = 0;
      if (request.has_param("after"))
        after = std::strtoull(request.get_param_value("after").c_str(), nullptr, 10);
      events(response, after);
    });
    server.Post("/api/command", [this](const httplib::Request& request, httplib::Response& response) {
      command(request, response);
    });
  }

 private:
  bool readable(const httplib::Request& request, httplib::Response& response) const {
    if (rispa::web::may_read(token_, request.get_header_value(kTokenHeader), request.remote_addr,
                             request.get_header_value("Host")))
      return true;
    send_json(response, {{"ok", false}, {"error", "off loopback the view needs the token (X-Rispa-Token)"}},
              403);
    return false;
  }

  // Server-Sent Events: "update" events with the new samples and the status, at most every 100 ms, and a
  // comment every second while nothing changes (so a vanished rispa-web is noticed by the page).
  void events(httplib::Response& response, uint64_t after) {
    struct Cursor {
      uint64_t version = 0;
      uint64_t after = 0;
    };
    auto cursor = std::make_shared<Cursor>(Cursor{0, after});
    response.set_header("Cache-Control", "no-store");
    response.set_chunked_content_provider(
        "text/event-stream", [this, cursor](std::size_t, httplib::DataSink& sink) {
          std::this_thread::sleep_for(std::chrono::milliseconds(100));  // batches the samples
          const auto view = history_.wait(cursor->version, cursor->after, std::chrono::milliseconds(1000));
          std::string event;
          if (view.version == cursor->version) {
            event = ": idle\n\n";
          } else {
            cursor->version = view.version;
            cursor->after = view.last_seq;
            event = "event: update\ndata: " +
                    view_json(view).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n\n";
          }
          return sink.write(event.data(), event.size());
        });
  }

  void command(const httplib::Request& request, httplib::Response& response) {
    if (!rispa::web::token_matches(token_, request.get_header_value(kTokenHeader))) {
      send_json(response, {{"ok", false}, {"error", "control actions need the token (X-Rispa-Token header)"}},
                403);
      return;
    }
    const nlohmann::json body = nlohmann::json::parse(request.body, nullptr, false);
    if (!allowed_command(body)) {
      send_json(response,
                {{"ok", false},
                 {"error", "not a command of the page (arm, disarm, stop, reset, program, protocol)"}},
                400);
      return;
    }
    try {
      rispa::service::CommandClient client(options_.socket_path, std::chrono::milliseconds(30000));
      const nlohmann::json reply = client.request(body);
      std::cerr << "rispa-web: " << body["cmd"].get<std::string>() << " from " << request.remote_addr << ": "
                << (reply.value("ok", false) ? "ok" : reply.value("error", std::string("refused")))
                << std::endl;
      send_json(response, reply);
    } catch (const std::exception& error) {
      send_json(response, {{"ok", false}, {"error", std::string("rispad: ") + error.what()}}, 502);
    }
  }

  Options options_;
  std::string token_;
  rispa::web::History history_;
  rispa::web::Feed feed_;
};

int run(int argc, char** argv) {
  CLI::App app{"rispa-web: rispad's live view and controls in a browser"};
  Options options;
  app.add_option("--socket", options.socket_path, "rispad's command socket")->capture_default_str();
  app.add_option("--listen", options.listen, "HOST:PORT to serve on (loopback unless you mean it)")
      ->capture_default_str();
  app.add_option("--token-file", options.token_file, "the control token (first line)")->capture_default_str();
  app.add_option("--rate", options.rate_hz, "samples per second taken from rispad and kept")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  app.add_option("--history-s", options.history_s, "seconds of history kept (at --rate)")
      ->check(CLI::Range(60.0, 86400.0))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  rispa::web::ListenAddress address;
  std::string token;
  try {
    address = rispa::web::parse_listen(options.listen);
  } catch (const std::exception& error) {
    std::cerr << "rispa-web: " << error.what() << std::endl;
    return 2;
  }
  try {
    token = rispa::web::read_token(options.token_file);
  } catch (const std::exception& error) {
    std::cerr << "rispa-web: " << error.what() << ": control actions are refused (read-only view)"
              << std::endl;
  }

  // SIGTERM / SIGINT end the server from a thread of their own (httplib's stop() is not signal-safe).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  httplib::Server server;
  // httplib's hook hands the queue over as a raw pointer; the server deletes it when listening ends.
  server.new_task_queue = [] {
    return new httplib::ThreadPool(16);  // NOLINT(cppcoreguidelines-owning-memory)
  };
  auto web = std::make_unique<Web>(options, token);
  web->routes(server);
  if (!server.bind_to_port(address.host, address.port)) {
    std::cerr << "rispa-web: cannot listen on " << options.listen << std::endl;
    return 2;
  }
  std::thread stopper([&server, &stop_signals] {
    int signal_number = 0;
    sigwait(&stop_signals, &signal_number);
    server.stop();
  });
  std::cerr << "rispa-web: serving http://" << options.listen << "/ (rispad at " << options.socket_path << ")"
            << std::endl;
  server.listen_after_bind();
  if (stopper.joinable()) {
    // Ended otherwise: the stopper still waits in sigwait, and this signal only wakes it (SIGTERM is
    // blocked in every thread, so it terminates nothing).
    pthread_kill(stopper.native_handle(), SIGTERM);  // NOLINT(bugprone-bad-signal-to-kill-thread)
    stopper.join();
  }
  return 0;
}

}  // namespace

// Whatever escapes the server's setup ends the program with its message (rather than std::terminate).
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "rispa-web: %s\n", error.what());
    return 2;
  }
}
