#include "netns.hpp"

#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "process.hpp"

namespace bpe::launch {
namespace {

constexpr const char* kTable = "bridge bpe_faults";
constexpr int kPpm = 1000000;  // numgen resolution: probabilities in millionths

int ppm(double p) {
  return static_cast<int>(std::lround(std::clamp(p, 0.0, 1.0) * kPpm));
}

std::string pair_elements(const std::vector<std::pair<int, int>>& pairs) {
  std::ostringstream s;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    s << (k ? ", " : "") << NetnsPlan::vehicle_address(pairs[k].first) << " . "
      << NetnsPlan::vehicle_address(pairs[k].second);
  }
  return s.str();
}

std::string chain(std::size_t i) { return std::string("f").append(std::to_string(i)); }

/// The mean time a directed link stays in the bad state: 1 / p_leave ticks of h.
double burst_seconds(const FaultSpec& f, double h) { return h / std::max(f.p_leave, 1e-9); }

}  // namespace

std::string NetnsPlan::host_address(int host) {
  return "10.78." + std::to_string(host / 256) + "." + std::to_string(host % 256);
}

std::vector<std::string> NetnsPlan::all_namespaces() const {
  std::vector<std::string> v{ground_ns()};
  for (int i = 0; i < n; ++i) v.push_back(vehicle_ns(i));
  v.push_back(switch_ns());
  return v;
}

int netns_owner(const std::string& name) {
  static const std::regex re(std::string("^") + kNetnsPrefix + "([0-9]{1,9})-[a-z0-9]+$");
  std::smatch m;
  if (!std::regex_match(name, m, re)) return -1;
  return std::stoi(m[1].str());
}

int dds_port_base(int domain) { return 7400 + kDdsPortsPerDomain * domain; }

std::string netns_cyclone_config(const NetnsPlan& plan) {
  std::ostringstream x;
  x << R"(<?xml version="1.0" encoding="UTF-8" ?>
<!-- Written by bpe-launch for the netns substrate: every machine of the run is a network
     namespace with one interface (eth0) on a bridge; unicast discovery to every machine, no
     multicast. A machine runs at most two processes (world and monitor share one). The
     participant lease is longer than the loopback one (3 s) so that a partition of a few
     seconds in the switch does not make both sides delete and rediscover each other; a process
     that dies is still seen lost by the liveliness of its status (1.5 s). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="eth0" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>9</MaxAutoParticipantIndex>
      <Peers>
)";
  x << "        <Peer address=\"" << NetnsPlan::ground_address() << "\" />\n";
  for (int i = 0; i < plan.n; ++i) {
    x << "        <Peer address=\"" << NetnsPlan::vehicle_address(i) << "\" />\n";
  }
  x << R"(      </Peers>
      <LeaseDuration>10s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
)";
  return x.str();
}

std::vector<std::pair<int, int>> fault_pairs(const FaultSpec& f, int n) {
  std::vector<std::pair<int, int>> v;
  if (f.kind == FaultKind::kLoss || f.kind == FaultKind::kBurstLoss) {
    if (f.all_links) {
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b)
          if (a != b) v.emplace_back(a, b);
    } else {
      std::set<std::pair<int, int>> seen;
      for (const auto& l : f.links) {
        if (l.first != l.second && l.first >= 0 && l.first < n && l.second >= 0 &&
            l.second < n && seen.insert(l).second) {
          v.push_back(l);
        }
      }
    }
  } else if (f.kind == FaultKind::kPartition) {
    std::vector<int> group(static_cast<std::size_t>(n), -1);
    for (std::size_t g = 0; g < f.groups.size(); ++g) {
      for (int a : f.groups[g]) {
        if (a >= 0 && a < n) group[static_cast<std::size_t>(a)] = static_cast<int>(g);
      }
    }
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        const int ga = group[static_cast<std::size_t>(a)], gb = group[static_cast<std::size_t>(b)];
        if (a != b && ga >= 0 && gb >= 0 && ga != gb) v.emplace_back(a, b);
      }
  }
  return v;
}

std::string nft_table(const std::vector<NetFault>& faults, int n, int domain, double h) {
  const int base = dds_port_base(domain);
  std::ostringstream t;
  t << "table " << kTable << " {\n  set vehicles {\n    type ipv4_addr\n    elements = { ";
  for (int i = 0; i < n; ++i) t << (i ? ", " : "") << NetnsPlan::vehicle_address(i);
  t << " }\n  }\n";
  for (const NetFault& f : faults) {
    const std::string c = chain(f.index);
    t << "  set " << c << "_links {\n    type ipv4_addr . ipv4_addr\n    elements = { "
      << pair_elements(f.pairs) << " }\n  }\n";
    if (f.spec.kind == FaultKind::kBurstLoss) {
      const long ms = std::max(1L, std::lround(1000.0 * burst_seconds(f.spec, h)));
      t << "  set " << c << "_bad {\n    type ipv4_addr . ipv4_addr\n    flags dynamic, timeout\n"
        << "    timeout " << ms << "ms\n  }\n";
    }
    t << "  counter " << c << "_cross {}\n  counter " << c << "_dropped {}\n";
  }
  t << "  chain forward {\n    type filter hook forward priority 0; policy accept;\n";
  for (const NetFault& f : faults) {
    t << "    ip saddr @vehicles ip daddr @vehicles udp dport " << base << "-"
      << base + kDdsPortsPerDomain - 1 << " jump " << chain(f.index) << "\n";
  }
  t << "  }\n";
  for (const NetFault& f : faults) {
    const std::string c = chain(f.index);
    t << "  chain " << c << " {\n    ip saddr . ip daddr != @" << c << "_links return\n"
      << "    counter name " << c << "_cross\n    jump " << c << "_on\n  }\n";
    t << "  chain " << c << "_on {\n  }\n";
  }
  t << "}\n";
  return t.str();
}

std::string nft_window_on(const NetFault& f, double /*h*/) {
  const std::string c = chain(f.index);
  const std::string add = std::string("add rule ") + kTable + " " + c + "_on ";
  const std::string drop = " counter name " + c + "_dropped drop\n";
  const std::string in_bad = "ip saddr . ip daddr @" + c + "_bad ";
  auto chance = [](double p) {
    return "numgen random mod " + std::to_string(kPpm) + " < " + std::to_string(ppm(p));
  };
  std::ostringstream r;
  switch (f.spec.kind) {
    case FaultKind::kLoss:
      r << add << chance(f.spec.p) << drop;
      break;
    case FaultKind::kPartition:
      r << add << "counter name " << c << "_dropped drop\n";
      break;
    case FaultKind::kBurstLoss:
      // Per packet of a directed pair: in the bad state (a set element that expires after the
      // mean bad duration) drop with p_bad; in the good state enter the bad one with p_enter
      // (this packet then counts as bad), else drop with p_good.
      r << add << in_bad << chance(f.spec.p_bad) << drop;
      r << add << in_bad << "return\n";
      r << add << chance(f.spec.p_enter) << " add @" << c << "_bad { ip saddr . ip daddr } "
        << chance(f.spec.p_bad) << drop;
      r << add << in_bad << "return\n";
      r << add << chance(f.spec.p_good) << drop;
      break;
    default:
      break;
  }
  return r.str();
}

std::string nft_window_off(const NetFault& f) {
  const std::string c = chain(f.index);
  std::string s = std::string("flush chain ") + kTable + " " + c + "_on\n";
  if (f.spec.kind == FaultKind::kBurstLoss) s += std::string("flush set ") + kTable + " " + c + "_bad\n";
  return s;
}

std::map<std::string, std::uint64_t> parse_nft_counters(const std::string& listing) {
  std::map<std::string, std::uint64_t> m;
  static const std::regex re(R"(counter\s+([A-Za-z0-9_]+)\s*\{\s*packets\s+([0-9]+))");
  for (auto it = std::sregex_iterator(listing.begin(), listing.end(), re);
       it != std::sregex_iterator(); ++it) {
    m[(*it)[1].str()] = std::stoull((*it)[2].str());
  }
  return m;
}

// ---- Netns

Netns::Netns(NetnsPlan plan, std::string ip, std::string nft)
    : plan_(std::move(plan)), ip_(std::move(ip)), nft_(std::move(nft)) {
  remove_leftovers(ip_);
  try {
    const std::string sw = plan_.switch_ns();
    ip_cmd({"netns", "add", sw});
    made_.push_back(sw);
    ip_cmd({"-n", sw, "link", "add", "br0", "type", "bridge"});
    ip_cmd({"-n", sw, "link", "set", "br0", "up"});
    auto machine = [&](const std::string& ns, const std::string& port, const std::string& addr) {
      ip_cmd({"netns", "add", ns});
      made_.push_back(ns);
      ip_cmd({"link", "add", "eth0", "netns", ns, "type", "veth", "peer", "name", port, "netns",
              sw});
      ip_cmd({"-n", sw, "link", "set", port, "master", "br0", "up"});
      ip_cmd({"-n", ns, "link", "set", "lo", "up"});
      ip_cmd({"-n", ns, "addr", "add", addr + "/16", "dev", "eth0"});
      ip_cmd({"-n", ns, "link", "set", "eth0", "up"});
    };
    machine(plan_.ground_ns(), "g", NetnsPlan::ground_address());
    for (int i = 0; i < plan_.n; ++i) {
      machine(plan_.vehicle_ns(i), std::string("v").append(std::to_string(i + 1)),
              NetnsPlan::vehicle_address(i));
    }
  } catch (...) {
    teardown();
    throw;
  }
}

Netns::~Netns() { teardown(); }

void Netns::teardown() {
  // Machines first (their veths go with them), the switch last.
  for (auto it = made_.rbegin(); it != made_.rend(); ++it) {
    try {
      run_command({ip_, "netns", "del", *it});
    } catch (...) {
    }
  }
  made_.clear();
}

void Netns::ip_cmd(const std::vector<std::string>& args) const {
  std::vector<std::string> argv{ip_};
  argv.insert(argv.end(), args.begin(), args.end());
  const CommandResult r = run_command(argv);
  if (!r.ok()) {
    throw std::runtime_error("netns substrate: `" + join_command(argv) + "` failed: " + r.output);
  }
}

std::vector<std::string> Netns::exec_prefix(const std::string& ns) const {
  return {ip_, "netns", "exec", ns};
}

void Netns::nft_apply(const std::string& text) const {
  if (nft_.empty()) throw std::runtime_error("netns substrate: nft is not installed");
  const CommandResult r = run_command({ip_, "netns", "exec", plan_.switch_ns(), nft_, "-f", "-"}, text);
  if (!r.ok()) {
    throw std::runtime_error("netns substrate: nft in " + plan_.switch_ns() + " failed: " +
                             r.output + "\n--- input:\n" + text);
  }
}

std::map<std::string, std::uint64_t> Netns::counters() const {
  if (nft_.empty()) return {};
  const CommandResult r = run_command(
      {ip_, "netns", "exec", plan_.switch_ns(), nft_, "list", "counters", "table", "bridge",
       "bpe_faults"});
  return r.ok() ? parse_nft_counters(r.output) : std::map<std::string, std::uint64_t>{};
}

std::vector<std::string> Netns::remove_leftovers(const std::string& ip) {
  std::vector<std::string> removed;
  const CommandResult r = run_command({ip, "netns", "list"});
  if (!r.ok()) return removed;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    const std::string name = line.substr(0, line.find(' '));
    const int pid = netns_owner(name);
    if (pid <= 0) continue;
    if (kill(pid, 0) == 0 || errno == EPERM) continue;  // that launcher still runs
    // The processes of that run still in it (its launcher was killed before it could stop
    // them) go with it: deleting the name alone would leave them running, unreachable.
    int killed = 0;
    const CommandResult pids = run_command({ip, "netns", "pids", name});
    if (pids.ok()) {
      std::istringstream in(pids.output);
      for (long p = 0; in >> p;) {
        if (p > 1 && kill(static_cast<pid_t>(p), SIGKILL) == 0) ++killed;
      }
    }
    if (run_command({ip, "netns", "del", name}).ok()) {
      removed.push_back(killed > 0 ? name + " (and its " + std::to_string(killed) +
                                         " process(es), killed)"
                                   : name);
    }
  }
  return removed;
}

}  // namespace bpe::launch
