// AgentNode (agent_node.hpp): the dimension dispatch and the forwarding to the implementation.
// One idea a file: what both kinds of agent share (receiving, sensing buffer, inboxes, status,
// input, output) is agent_common.hpp; the decentralized path (edge observers, distributed
// observer, replay of late data) agent_decentralized.hpp; the centralized path
// agent_centralized.hpp; the continuous model's adapter agent_continuous.hpp; the replay
// mechanism shared with the central estimator replay_history.hpp.
#include "bpe/runtime/agent_node.hpp"

#include "agent_centralized.hpp"
#include "agent_continuous.hpp"
#include "agent_decentralized.hpp"

namespace bpe {

namespace {

template <int D>
std::unique_ptr<AgentNode::Impl> make(const Scenario& s, int id, std::uint32_t incarnation,
                                      std::int64_t start, double scale) {
  if (s.observer == ObserverKind::kCentralized) {
    return std::make_unique<detail::CentralizedAgent<D>>(s, id, incarnation, start, scale);
  }
  return std::make_unique<detail::DecentralizedAgent<D>>(s, id, incarnation, start, scale);
}

}  // namespace

AgentNode::AgentNode(const Scenario& scenario, int id, std::uint32_t incarnation,
                     std::int64_t start_tick, std::optional<double> validation_scale) {
  const double scale = validation_scale ? *validation_scale : scenario_scale(scenario);
  if (scenario.d == 2) {
    impl_ = make<2>(scenario, id, incarnation, start_tick, scale);
  } else if (scenario.d == 3) {
    impl_ = make<3>(scenario, id, incarnation, start_tick, scale);
  } else {
    impl_ = make<Eigen::Dynamic>(scenario, id, incarnation, start_tick, scale);
  }
}
AgentNode::~AgentNode() = default;
AgentNode::AgentNode(AgentNode&&) noexcept = default;
AgentNode& AgentNode::operator=(AgentNode&&) noexcept = default;

int AgentNode::id() const { return impl_->id(); }
void AgentNode::on_sensing(const SensingMsg& m) { impl_->on_sensing(m); }
void AgentNode::on_estimate(const EstimateMsg& m) { impl_->on_estimate(m); }
void AgentNode::hold_input(const std::vector<double>& u) { impl_->hold_input(u); }
bool AgentNode::ready(std::int64_t k) const { return impl_->ready(k); }
std::string AgentNode::waiting_for(std::int64_t k) const { return impl_->waiting_for(k); }
const AgentOutput& AgentNode::step(std::int64_t k) { return impl_->step(k, false, 0.0); }
const AgentOutput& AgentNode::step_realtime(std::int64_t k, double now) {
  return impl_->step(k, true, now);
}
StatusMsg AgentNode::status(std::int32_t state) const { return impl_->status(state); }
std::uint64_t AgentNode::rejected() const { return impl_->rejected(); }
int AgentNode::state_size() const { return impl_->state_size(); }
void AgentNode::pack(Eigen::Ref<Vec> y_i) const { impl_->pack(y_i); }
void AgentNode::unpack(const Eigen::Ref<const Vec>& y_i) { impl_->unpack(y_i); }
EstimateMsg AgentNode::snapshot(double t, const Eigen::Ref<const Vec>& y_i,
                                const EstimateMsg* central) const {
  return impl_->snapshot(t, y_i, central);
}
void AgentNode::derivative(double t, const Eigen::Ref<const Vec>& y_i, const SensingMsg& sensing,
                           const std::vector<EstimateMsg>& snapshots, Eigen::Ref<Vec> dy_i) const {
  impl_->derivative(t, y_i, sensing, snapshots, dy_i);
}

}  // namespace bpe
