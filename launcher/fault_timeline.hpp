#pragma once
// What bpe-launch does to a run from its fault schedule (the scenario's `faults:`), in scenario
// time: in real time, crash (SIGKILL of the vehicle's process group, a new incarnation spawned at
// the restart time) and pause (SIGSTOP, SIGCONT); on the netns substrate in real time also the
// network faults (loss, burst_loss, partition) as nftables rules in the switch namespace, added
// at the window's start and removed at its end. In lockstep the launcher applies nothing: the
// processes emulate every fault deterministically. A pure function of the schedule, so that it
// can be checked without processes.

#include <cstddef>
#include <string>
#include <vector>

#include "bpe/scenario/scenario.hpp"

namespace bpe::launch {

enum class Substrate { kEmulated, kNetns };

enum class ActionKind {
  kKill,     ///< SIGKILL to the agent's process group (crash)
  kRestart,  ///< spawn the agent's command again (crash with restart)
  kStop,     ///< SIGSTOP to the agent's process group (pause starts)
  kCont,     ///< SIGCONT (pause ends)
  kNetOn,    ///< the fault's nftables rules go in (netns)
  kNetOff,   ///< the fault's nftables rules come out (netns)
};

const char* to_string(ActionKind k);

struct FaultAction {
  double t = 0.0;         ///< scenario seconds (>= 0)
  ActionKind kind = ActionKind::kKill;
  int agent = -1;         ///< 0-based; process actions only
  std::size_t fault = 0;  ///< index in the schedule
};

struct Timeline {
  std::vector<FaultAction> actions;  ///< by time; at equal times ends (cont, restart, net off)
                                     ///< before starts (kill, stop, net on), then schedule order
  std::vector<std::string> notes;    ///< what the launcher does not apply, and why
};

/// Kinds that the netns substrate applies in the switch (nftables) instead of the processes.
bool applied_by_network(FaultKind k);

/// A description of fault `f` for logs: "crash agent 3 at 3.00 s, restart at 5.00 s".
std::string describe_fault(const FaultSpec& f);

/// The actions for `faults` in a run of `n` agents lasting `duration` seconds. `realtime` false
/// (lockstep): no actions, a note if there are process or network faults. Windows that start at
/// or after `duration` are left out with a note; a restart at or after it too; a pause that lasts
/// past the end is continued at `duration`; a network window that lasts past it is removed with
/// the namespaces.
/// @throws std::invalid_argument for an agent outside 0..n-1 or two process faults of one agent
/// whose windows overlap (a crash without restart lasts to the end of the run).
Timeline fault_timeline(const std::vector<FaultSpec>& faults, int n, double duration,
                        bool realtime, Substrate substrate);

}  // namespace bpe::launch
