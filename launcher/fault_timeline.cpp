#include "fault_timeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace bpe::launch {
namespace {

std::string secs(double t) {
  if (std::isinf(t)) return "the end";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s", t);
  return buf;
}

/// "fault 2 (line 40)" or "fault 2".
std::string which(const FaultSpec& f, std::size_t i) {
  std::string s = "fault ";
  s += std::to_string(i + 1);
  if (f.line > 0) {
    s += " (line ";
    s += std::to_string(f.line);
    s += ")";
  }
  return s;
}

/// Ends first at equal times, so that a window that ends where the next begins frees the agent.
int order(ActionKind k) {
  switch (k) {
    case ActionKind::kCont:
    case ActionKind::kRestart:
    case ActionKind::kNetOff:
      return 0;
    case ActionKind::kKill:
    case ActionKind::kStop:
    case ActionKind::kNetOn:
      return 1;
  }
  return 1;
}

}  // namespace

const char* to_string(ActionKind k) {
  switch (k) {
    case ActionKind::kKill:
      return "kill";
    case ActionKind::kRestart:
      return "restart";
    case ActionKind::kStop:
      return "stop";
    case ActionKind::kCont:
      return "continue";
    case ActionKind::kNetOn:
      return "network fault on";
    case ActionKind::kNetOff:
      return "network fault off";
  }
  return "?";
}

bool applied_by_network(FaultKind k) {
  return k == FaultKind::kLoss || k == FaultKind::kBurstLoss || k == FaultKind::kPartition;
}

std::string describe_fault(const FaultSpec& f) {
  std::string agent = "agent ";
  agent += std::to_string(f.agent + 1);
  switch (f.kind) {
    case FaultKind::kCrash:
      return "crash " + agent + " at " + secs(f.from) +
             (f.restart ? ", restart at " + secs(f.until) : ", no restart");
    case FaultKind::kPause:
      return "pause " + agent + " " + secs(f.from) + " to " + secs(f.until);
    case FaultKind::kClock: {
      char buf[96];
      std::snprintf(buf, sizeof buf, " offset %+.6g s drift %+.6g ppm", f.offset, f.drift_ppm);
      return "clock " + agent + buf + " " + secs(f.from) + " to " + secs(f.until);
    }
    default:
      return std::string(to_string(f.kind)) + " " + secs(f.from) + " to " + secs(f.until);
  }
}

Timeline fault_timeline(const std::vector<FaultSpec>& faults, int n, double duration, bool realtime,
                        Substrate substrate) {
  Timeline tl;
  // Validation first, whatever the mode: the same schedule must be good for both.
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const FaultSpec& f = faults[i];
    if (!f.process_fault()) continue;
    if (f.agent < 0 || f.agent >= n) {
      throw std::invalid_argument(which(f, i) + ": " + std::string(to_string(f.kind)) +
                                  " of agent " + std::to_string(f.agent + 1) +
                                  ", not an agent of the run (1.." + std::to_string(n) + ")");
    }
    if (!(f.until > f.from)) {
      throw std::invalid_argument(which(f, i) + ": " + describe_fault(f) +
                                  ": the window ends before it starts");
    }
    for (std::size_t j = 0; j < i; ++j) {
      const FaultSpec& g = faults[j];
      if (g.process_fault() && g.agent == f.agent && f.from < g.until && g.from < f.until) {
        throw std::invalid_argument(which(f, i) + " (" + describe_fault(f) + ") overlaps " +
                                    which(g, j) + " (" + describe_fault(g) +
                                    "): one process fault of an agent at a time");
      }
    }
  }

  bool any_process = false, any_network = false;
  for (const FaultSpec& f : faults) {
    any_process = any_process || f.process_fault();
    any_network = any_network || applied_by_network(f.kind);
  }
  if (!realtime) {
    if (any_process) {
      tl.notes.push_back(
          "lockstep: crash and pause are emulated by the processes (deterministically); the "
          "launcher signals none");
    }
    if (any_network && substrate == Substrate::kNetns) {
      tl.notes.push_back(
          "lockstep: loss, burst_loss and partition stay emulated by the processes (their "
          "windows are in ticks, not wall-clock time); the switch drops nothing");
    }
    return tl;
  }

  auto add = [&](double t, ActionKind k, int agent, std::size_t i) {
    tl.actions.push_back({std::max(t, 0.0), k, agent, i});
  };
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const FaultSpec& f = faults[i];
    const bool process = f.process_fault();
    const bool network = substrate == Substrate::kNetns && applied_by_network(f.kind);
    if (!process && !network) continue;
    if (f.from >= duration) {
      tl.notes.push_back(which(f, i) + " (" + describe_fault(f) + ") starts at or after the " +
                         "end of the run (" + secs(duration) + "): never applied");
      continue;
    }
    if (f.kind == FaultKind::kCrash) {
      add(f.from, ActionKind::kKill, f.agent, i);
      if (f.restart && f.until < duration) {
        add(f.until, ActionKind::kRestart, f.agent, i);
      } else if (f.restart) {
        tl.notes.push_back(which(f, i) + " (" + describe_fault(f) + "): the restart is at or " +
                           "after the end of the run (" + secs(duration) + "): not restarted");
      }
    } else if (f.kind == FaultKind::kPause) {
      add(f.from, ActionKind::kStop, f.agent, i);
      if (f.until < duration) {
        add(f.until, ActionKind::kCont, f.agent, i);
      } else {
        tl.notes.push_back(which(f, i) + " (" + describe_fault(f) + ") lasts past the end of " +
                           "the run: continued at " + secs(duration) + " to finish");
        add(duration, ActionKind::kCont, f.agent, i);
      }
    } else {
      add(f.from, ActionKind::kNetOn, -1, i);
      if (f.until < duration) add(f.until, ActionKind::kNetOff, -1, i);
    }
  }
  std::stable_sort(tl.actions.begin(), tl.actions.end(),
                   [](const FaultAction& a, const FaultAction& b) {
                     if (a.t != b.t) return a.t < b.t;
                     return order(a.kind) < order(b.kind);
                   });
  return tl;
}

}  // namespace bpe::launch
