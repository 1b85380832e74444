#pragma once
// The netns substrate of bpe-launch: one network namespace per vehicle and one for world and
// monitor ("ground"), each with one veth on a bridge in a switch namespace; Cyclone DDS with
// unicast discovery to every machine's address (no multicast); the schedule's loss, burst_loss
// and partition faults as nftables rules in the switch, matching only the DDS traffic (UDP to the
// domain's ports) between the vehicles concerned. The host's interfaces and firewall are never
// touched. The text generators are pure (unit-tested); class Netns runs `ip` and `nft` (root).

#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "bpe/scenario/scenario.hpp"

namespace bpe::launch {

/// Names and addresses of the machines of one run (n vehicles).
struct NetnsPlan {
  std::string prefix;  ///< "bpenet<launcher pid>": namespaces <prefix>-sw, -g, -v1 .. -vn
  int n = 0;
  static constexpr const char* kSubnet = "10.78.0.0/16";
  /// At most this many vehicles (addresses 10.78.0.2 .. in one /16).
  static constexpr int kMaxVehicles = 65000;

  std::string switch_ns() const { return prefix + "-sw"; }
  std::string ground_ns() const { return prefix + "-g"; }
  std::string vehicle_ns(int agent) const { return prefix + "-v" + std::to_string(agent + 1); }
  /// 10.78.0.1: world and monitor.
  static std::string ground_address() { return host_address(1); }
  /// Agent (0-based) i: host i + 2 of the subnet.
  static std::string vehicle_address(int agent) { return host_address(agent + 2); }
  static std::string host_address(int host);
  /// Every namespace, switch last.
  std::vector<std::string> all_namespaces() const;
};

/// The prefix of the namespaces bpe-launch creates, and the pid of the launcher that made a
/// namespace of that prefix (-1 if `name` is not one).
inline constexpr const char* kNetnsPrefix = "bpenet";
int netns_owner(const std::string& name);

/// First UDP port of a DDS domain (Cyclone's default mapping: 7400 + 250 domain); the domain
/// uses ports base .. base + 249 (kDdsPortsPerDomain).
int dds_port_base(int domain);
inline constexpr int kDdsPortsPerDomain = 250;

/// The Cyclone DDS configuration of every process on the substrate: interface eth0, no
/// multicast, unicast discovery to every machine's address (the ground lists itself too, it runs
/// two processes), few participant indices per machine.
std::string netns_cyclone_config(const NetnsPlan& plan);

/// The directed vehicle pairs (0-based from, to) whose DDS traffic fault `f` affects: loss and
/// burst_loss its `links` (every ordered pair when all_links), partition every ordered pair of
/// agents in different groups. Empty for other kinds.
std::vector<std::pair<int, int>> fault_pairs(const FaultSpec& f, int n);

/// One fault applied by the switch: its index in the schedule and the pairs it matches.
struct NetFault {
  std::size_t index = 0;
  FaultSpec spec;
  std::vector<std::pair<int, int>> pairs;
};

/// The table `bridge bpe_faults` with, per fault, a set of its address pairs, counters
/// f<i>_cross (its packets, whether in the window or not) and f<i>_dropped, and an empty chain
/// f<i>_on that the window fills. Only UDP to the domain's ports between vehicles is looked at.
std::string nft_table(const std::vector<NetFault>& faults, int n, int domain, double h);
/// The rules of fault `f`'s window (nft -f input): loss: Bernoulli per packet; partition: every
/// packet; burst_loss: a two-state chain per directed pair in the kernel (see deploy/README.md).
std::string nft_window_on(const NetFault& f, double h);
/// Empties the window's chain (and the burst state).
std::string nft_window_off(const NetFault& f);
/// Packets per counter name from `nft list counters` output.
std::map<std::string, std::uint64_t> parse_nft_counters(const std::string& listing);

/// The namespaces of a run, created by the constructor and deleted by the destructor (after
/// the processes in them are gone). Needs root, `ip` and, for network faults, `nft`.
class Netns {
 public:
  /// Removes leftovers of launchers that are no longer running, then builds the substrate.
  /// @throws std::runtime_error naming the command that failed and its output.
  Netns(NetnsPlan plan, std::string ip, std::string nft);
  ~Netns();
  Netns(const Netns&) = delete;
  Netns& operator=(const Netns&) = delete;

  const NetnsPlan& plan() const { return plan_; }
  /// The command prefix that runs a program in namespace `ns`.
  std::vector<std::string> exec_prefix(const std::string& ns) const;
  /// nft -f - in the switch. @throws std::runtime_error with nft's message.
  void nft_apply(const std::string& text) const;
  /// Packets per counter of table bpe_faults (empty if it cannot be listed).
  std::map<std::string, std::uint64_t> counters() const;
  /// Deletes the namespaces now (idempotent).
  void teardown();

  /// Deletes namespaces named <kNetnsPrefix><pid>-* whose launcher pid is not running, after
  /// killing the processes still in them (`ip netns pids`); returns their names (with the number
  /// of processes killed, if any).
  static std::vector<std::string> remove_leftovers(const std::string& ip);

 private:
  void ip_cmd(const std::vector<std::string>& args) const;

  NetnsPlan plan_;
  std::string ip_, nft_;
  std::vector<std::string> made_;  ///< namespaces created, in order
};

}  // namespace bpe::launch
