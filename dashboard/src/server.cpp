#include "bpe/dashboard/server.hpp"

#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <thread>

namespace bpe::dashboard {

namespace {

/// Serves `body` as it is. Debian's cpp-httplib compresses a body given with set_content for
/// every request whose client accepts Brotli (every browser does), at Brotli's highest quality:
/// the page's scripts (three.js and Chart.js, about 800 KB) then cost the monitor about 1.3 s of
/// CPU per page load, on the cores the run needs. A body given by a sized content provider is
/// sent uncompressed (loopback or a LAN: the bytes cost nothing). `keep` holds the bytes alive
/// until the response is sent.
void send_plain(httplib::Response& res, const char* data, std::size_t size, const char* mime,
                std::shared_ptr<const std::string> keep = nullptr) {
  res.set_content_provider(
      size, mime,
      [data, size, keep](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
        if (offset >= size) return false;
        return sink.write(data + offset, std::min(length, size - offset));
      });
}

}  // namespace

struct Server::Impl {
  const RunStore* store;
  httplib::Server http;
  std::thread thread;
  int port = 0;
  std::atomic<int> clients{0};
  std::atomic<bool> stopping{false};
};

Server::Server(const RunStore& store, const std::string& bind, int port)
    : impl_(std::make_unique<Impl>()) {
  Impl& im = *impl_;
  im.store = &store;
  auto page = std::make_shared<const std::string>(live_page());
  im.http.Get("/", [page](const httplib::Request&, httplib::Response& res) {
    send_plain(res, page->data(), page->size(), "text/html; charset=utf-8", page);
  });
  for (const Asset& a : assets()) {
    if (a.path == "/") continue;
    im.http.Get(std::string(a.path),
                [a, mime = std::string(a.mime)](const httplib::Request&, httplib::Response& res) {
                  send_plain(res, a.bytes.data(), a.bytes.size(), mime.c_str());
                });
  }
  im.http.Get("/api/state", [&im](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    auto body = std::make_shared<const std::string>(im.store->full().dump());
    send_plain(res, body->data(), body->size(), "application/json", body);
  });
  im.http.Get("/api/events", [&im](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    ++im.clients;
    // Each client its own cursors: the first event carries the whole run.
    auto cursor = std::make_shared<RunStore::Cursor>();
    auto seen = std::make_shared<std::uint64_t>(~std::uint64_t{0});
    res.set_chunked_content_provider(
        "text/event-stream",
        [&im, cursor, seen](std::size_t, httplib::DataSink& sink) {
          const auto period = std::chrono::duration<double>(1.0 / kEventHz);
          // Wait for a change, a period at a time (and keep the connection alive meanwhile).
          for (int k = 0; k < 4 && !im.stopping; ++k) {
            const std::uint64_t v = im.store->version();
            if (v != *seen) {
              *seen = v;
              const std::string msg = "data: " + im.store->since(*cursor).dump() + "\n\n";
              if (!sink.write(msg.data(), msg.size())) return false;
              std::this_thread::sleep_for(period);
              return true;
            }
            std::this_thread::sleep_for(period);
          }
          if (im.stopping) {
            sink.done();
            return true;
          }
          static const std::string ping = ": ping\n\n";
          return sink.write(ping.data(), ping.size());
        },
        [&im](bool) { --im.clients; });
  });
  // One request per connection: a browser keeps the connections of the page and its scripts
  // open, and the library serves an idle kept-alive connection by polling it every few
  // milliseconds until its timeout (5 s), a thread's wake-ups the monitor pays on the run's cores.
  // The page's few requests cost a new local connection each instead; the event stream is one
  // long response.
  im.http.set_keep_alive_max_count(1);
  if (port == 0) {
    im.port = im.http.bind_to_any_port(bind);
  } else {
    im.port = im.http.bind_to_port(bind, port) ? port : -1;
  }
  if (im.port <= 0) {
    throw std::runtime_error("the dashboard cannot listen on " + bind + ":" + std::to_string(port));
  }
  im.thread = std::thread([&im] { im.http.listen_after_bind(); });
}

Server::~Server() {
  impl_->stopping = true;
  impl_->http.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

int Server::port() const { return impl_->port; }
int Server::clients() const { return impl_->clients; }

}  // namespace bpe::dashboard
