#include "bpe/core/graph.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

namespace bpe {

namespace {

// Agents are 0-based in code, 1-based in messages (as in the paper and the scenario files).
std::string edge_name(int k, const Edge& e) {
  return "edge " + std::to_string(k + 1) + " (" + std::to_string(e.i + 1) + ", " +
         std::to_string(e.j + 1) + ")";
}

}  // namespace

Graph::Graph(int n, std::vector<Edge> edges) : n_(n), edges_(std::move(edges)) {
  if (n_ < 2) {
    throw std::invalid_argument("graph: need at least 2 agents, got " + std::to_string(n_));
  }
  incident_.resize(static_cast<std::size_t>(n_));
  for (int k = 0; k < num_edges(); ++k) {
    const Edge& e = edges_[k];
    if (e.i < 0 || e.i >= n_ || e.j < 0 || e.j >= n_) {
      throw std::invalid_argument("graph: " + edge_name(k, e) + " refers to an agent outside 1.." +
                                  std::to_string(n_));
    }
    if (e.i == e.j) {
      throw std::invalid_argument("graph: " + edge_name(k, e) + " is a self loop");
    }
    for (int l : incident_[static_cast<std::size_t>(e.i)]) {  // earlier edges at e.i, ascending
      const Edge& f = edges_[l];
      if ((f.i == e.i && f.j == e.j) || (f.i == e.j && f.j == e.i)) {
        throw std::invalid_argument("graph: " + edge_name(k, e) + " repeats " + edge_name(l, f) +
                                    " (the graph is undirected)");
      }
    }
    incident_[static_cast<std::size_t>(e.i)].push_back(k);
    incident_[static_cast<std::size_t>(e.j)].push_back(k);
  }
}

Mat Graph::incidence() const {
  Mat H = Mat::Zero(num_edges(), n_);
  for (int k = 0; k < num_edges(); ++k) {
    H(k, edges_[k].i) = 1.0;
    H(k, edges_[k].j) = -1.0;
  }
  return H;
}

Mat Graph::incidence_bar(int d) const {
  BPE_DEMAND(d >= 1);
  Mat Hbar = Mat::Zero(d * num_edges(), d * n_);
  for (int k = 0; k < num_edges(); ++k) {
    Hbar.block(d * k, d * edges_[k].i, d, d).setIdentity();
    Hbar.block(d * k, d * edges_[k].j, d, d) = -Mat::Identity(d, d);
  }
  return Hbar;
}

Mat Graph::laplacian(int d) const {
  BPE_DEMAND(d >= 1);
  // eq:Laplacian, L = Hbar^T Hbar = (H^T H) (x) I_d, assembled edge by edge.
  Mat L = Mat::Zero(d * n_, d * n_);
  const Mat I = Mat::Identity(d, d);
  for (const Edge& e : edges_) {
    L.block(d * e.i, d * e.i, d, d) += I;
    L.block(d * e.j, d * e.j, d, d) += I;
    L.block(d * e.i, d * e.j, d, d) -= I;
    L.block(d * e.j, d * e.i, d, d) -= I;
  }
  return L;
}

bool Graph::connected() const {
  std::vector<std::vector<int>> adjacent(n_);
  for (const Edge& e : edges_) {
    adjacent[e.i].push_back(e.j);
    adjacent[e.j].push_back(e.i);
  }
  std::vector<bool> seen(n_, false);
  std::vector<int> queue{0};
  seen[0] = true;
  int reached = 1;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    for (int b : adjacent[queue[head]]) {
      if (!seen[b]) {
        seen[b] = true;
        ++reached;
        queue.push_back(b);
      }
    }
  }
  return reached == n_;
}

std::vector<int> Graph::neighbors(int a) const {
  BPE_DEMAND(a >= 0 && a < n_);
  std::vector<int> out;
  for (int k : incident_[static_cast<std::size_t>(a)]) {
    const Edge& e = edges_[k];
    out.push_back(e.i == a ? e.j : e.i);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int> Graph::incident_edges(int a) const {
  BPE_DEMAND(a >= 0 && a < n_);
  return incident_[static_cast<std::size_t>(a)];
}

int Graph::sign(int k, int a) const {
  BPE_DEMAND(k >= 0 && k < num_edges());
  if (edges_[k].i == a) return 1;
  if (edges_[k].j == a) return -1;
  return 0;
}

int Graph::find_edge(int a, int b) const {
  if (a < 0 || a >= n_) return -1;
  for (int k : incident_[static_cast<std::size_t>(a)]) {
    const Edge& e = edges_[k];
    if ((e.i == a && e.j == b) || (e.i == b && e.j == a)) return k;
  }
  return -1;
}

}  // namespace bpe
