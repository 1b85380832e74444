#pragma once
// The continuous model's adapter of the decentralized agent (in-process reference only). The
// node's state lives in a slice of the global ODE state: p^_i (d), v^_i (d), then per owned PE
// edge x_k (2d) and M_k (2d x 2d). The same innovation (eq:estimator_pi) and controller code runs
// as in the sampled model, on the instantaneous bearings and the neighbours' instantaneous
// snapshots.

#include "agent_decentralized.hpp"

namespace bpe::detail {

namespace continuous {
inline int edge_block(int d) { return 2 * d + 4 * d * d; }
}  // namespace continuous

template <int D>
int DecentralizedAgent<D>::state_size() const {
  return 2 * this->d_ + static_cast<int>(edges_.size()) * continuous::edge_block(this->d_);
}

template <int D>
void DecentralizedAgent<D>::pack(Eigen::Ref<Vec> y) const {
  const int d = this->d_;
  y.head(d) = dist_->p_hat();
  y.segment(d, d) = dist_->v_hat();
  for (std::size_t e = 0; e < edges_.size(); ++e) {
    const int o = 2 * d + static_cast<int>(e) * continuous::edge_block(d);
    y.segment(o, 2 * d) = edges_[e].x();
    y.segment(o + 2 * d, 4 * d * d) = edges_[e].M().reshaped();
  }
}

template <int D>
void DecentralizedAgent<D>::unpack(const Eigen::Ref<const Vec>& y) {
  const int d = this->d_;
  dist_->set(y.head(d), y.segment(d, d));
  for (std::size_t e = 0; e < edges_.size(); ++e) {
    const int o = 2 * d + static_cast<int>(e) * continuous::edge_block(d);
    const typename Edge_::State x = y.segment(o, 2 * d);
    const typename Edge_::Cov M = y.segment(o + 2 * d, 4 * d * d).reshaped(2 * d, 2 * d);
    edges_[e].set(x, M);
  }
}

template <int D>
EstimateMsg DecentralizedAgent<D>::snapshot(double t, const Eigen::Ref<const Vec>& y,
                                            const EstimateMsg*) const {
  const int d = this->d_;
  EstimateMsg e;
  e.header = {this->id_, this->inc_, 0};
  e.agent = this->id_;
  e.t = t;
  const VecDd p_hat = y.head(d);
  const VecDd v_hat = y.segment(d, d);
  for (const Nbr& nb : this->nbrs_) {
    if (!nb.owner) continue;
    const int o = 2 * d + nb.owned * continuous::edge_block(d);
    e.edges.push_back({nb.edge, to_payload(y.segment(o, d)), to_payload(y.segment(o + d, d))});
  }
  e.p_hat = to_payload(p_hat);
  e.v_hat = to_payload(v_hat);
  e.u = to_payload(this->input_continuous(t, p_hat, v_hat));
  return e;
}

template <int D>
void DecentralizedAgent<D>::derivative(double, const Eigen::Ref<const Vec>& y,
                                       const SensingMsg& sensing,
                                       const std::vector<EstimateMsg>& snapshots,
                                       Eigen::Ref<Vec> dy) const {
  const int d = this->d_;
  const VecDd p_hat = y.head(d);
  const VecDd v_hat = y.segment(d, d);
  const VecDd u_i = to_vec<D>(snapshots[this->id_].u, d);
  auto bearing_to = [&](int j, VecDd& g) {
    for (const BearingSample& b : sensing.bearings) {
      if (b.neighbor == j) {
        g = to_vec<D>(b.g, d);
        return true;
      }
    }
    return false;
  };
  typename DistributedObserver<D>::Innovation inn(d);
  for (const Nbr& nb : this->nbrs_) {
    const EstimateMsg& sj = snapshots[nb.j];
    const VecDd p_j = to_vec<D>(sj.p_hat, d);
    VecDd g;
    const bool have_g = bearing_to(nb.j, g);
    if (nb.owner) {
      // eq:observer_ij, relativeM with ubar = u_i - u_j.
      const int o = 2 * d + nb.owned * continuous::edge_block(d);
      const typename Edge_::State x = y.segment(o, 2 * d);
      const typename Edge_::Cov M = y.segment(o + 2 * d, 4 * d * d).reshaped(2 * d, 2 * d);
      typename Edge_::State dx;
      typename Edge_::Cov dM;
      BPE_DEMAND(have_g);
      edges_[nb.owned].derivative(x, M, g, u_i - to_vec<D>(sj.u, d), dx, dM);
      dy.segment(o, 2 * d) = dx;
      dy.segment(o + 2 * d, 4 * d * d) = dM.reshaped();
      inn.add_edge(MatDd::Identity(d, d), x.head(d), p_j);
    } else if (nb.pe) {
      VecDd pbar = VecDd::Zero(d);
      for (const EdgeEstimate& ee : sj.edges) {
        if (ee.edge == nb.edge) pbar = to_vec<D>(ee.pbar, d);
      }
      inn.add_edge(MatDd::Identity(d, d), -pbar, p_j);
    } else {
      BPE_DEMAND(have_g);
      inn.add_edge(projection(g), VecDd::Zero(d), p_j);
    }
  }
  if (this->id_ == this->s_.leader && sensing.has_fix) {
    inn.add_leader_fix(to_vec<D>(sensing.fix_p, d));
  }
  VecDd dp, dv;
  dist_->derivative(p_hat, v_hat, inn, u_i, dp, dv);
  dy.head(d) = dp;
  dy.segment(d, d) = dv;
}

}  // namespace bpe::detail
