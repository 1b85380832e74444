#include "bpe/dashboard/server.hpp"

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace bpe::dashboard {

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
  const std::string page = live_page();
  im.http.Get("/", [page](const httplib::Request&, httplib::Response& res) {
    res.set_content(page, "text/html; charset=utf-8");
  });
  for (const Asset& a : assets()) {
    if (a.path == "/") continue;
    im.http.Get(std::string(a.path), [a](const httplib::Request&, httplib::Response& res) {
      res.set_content(a.bytes.data(), a.bytes.size(), std::string(a.mime).c_str());
    });
  }
  im.http.Get("/api/state", [&im](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(im.store->full().dump(), "application/json");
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
  im.http.set_keep_alive_max_count(100);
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
