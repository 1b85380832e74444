#pragma once
// The live dashboard of bpe-monitor --dashboard PORT: an HTTP server (cpp-httplib, its own
// threads) on 127.0.0.1 by default, serving
//   /                 the formation page (page.hpp, live_page)
//   /assets/...       its scripts (built in: nothing is fetched from elsewhere)
//   /api/state        the whole run so far as JSON (RunStore::full)
//   /api/events       Server-Sent Events: at most kEventHz times a second, what changed since
//                     the previous event (new curve points and positions, the head)
// It reads only a RunStore; the monitor's loop fills the store and never waits for a client.
// A bind address other than loopback exposes the run's data, unauthenticated and unencrypted,
// to every host that can reach it.

#include <memory>
#include <string>

#include "bpe/dashboard/page.hpp"

namespace bpe::dashboard {

inline constexpr double kEventHz = 4.0;

class Server {
 public:
  /// Starts serving `store` (which must outlive the server) on bind:port; port 0 picks a free
  /// one. @throws std::runtime_error if the address cannot be bound.
  Server(const RunStore& store, const std::string& bind, int port);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;
  int port() const;
  /// Clients connected to /api/events now.
  int clients() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bpe::dashboard
