// The Python module `bpe`: scenario files, the in-process simulator (the columns of
// timeseries.csv as numpy arrays) and the building blocks of bpe::core (graph, bearing
// Laplacian, PE/BPE levels, the edge Riccati observer, the distributed observer).
// Agents and edges are 0-based here, as in the C++ API; files and outputs number agents from 1.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "bpe/core/distributed_observer.hpp"
#include "bpe/core/edge_observer.hpp"
#include "bpe/core/excitation.hpp"
#include "bpe/core/geometry.hpp"
#include "bpe/core/graph.hpp"
#include "bpe/report/report.hpp"
#include "bpe/runtime/simulator.hpp"
#include "bpe/scenario/scenario.hpp"
#include "bpe/scenario/version.hpp"

namespace py = pybind11;

namespace {

using EdgeObs = bpe::EdgeObserver<Eigen::Dynamic>;
using DistObs = bpe::DistributedObserver<Eigen::Dynamic>;

/// Rows (T x dim) of a 2-D array, or the entries of a list of vectors, as samples.
std::vector<bpe::Vec> samples_of(const Eigen::Ref<const Eigen::MatrixXd>& a) {
  std::vector<bpe::Vec> out;
  out.reserve(static_cast<std::size_t>(a.rows()));
  for (Eigen::Index k = 0; k < a.rows(); ++k) out.push_back(a.row(k).transpose());
  return out;
}

bpe::Graph make_graph(int n, const std::vector<std::pair<int, int>>& edges) {
  std::vector<bpe::Edge> e;
  e.reserve(edges.size());
  for (const auto& [i, j] : edges) e.push_back({i, j});
  return bpe::Graph(n, std::move(e));
}

const char* time_model_name(bpe::TimeModel m) {
  return m == bpe::TimeModel::kContinuous ? "continuous" : "sampled";
}

bpe::TimeModel parse_time_model(const std::string& s) {
  if (s == "continuous") return bpe::TimeModel::kContinuous;
  if (s == "sampled") return bpe::TimeModel::kSampled;
  throw py::value_error("time_model must be 'continuous' or 'sampled', got '" + s + "'");
}

double positive(const char* name, double x) {
  if (!(x > 0.0) || !std::isfinite(x)) {
    throw py::value_error(std::string(name) + " must be a number > 0, got " + std::to_string(x));
  }
  return x;
}

/// The columns of timeseries.csv, in its order, as ./bpe sim writes them (per-agent columns up
/// to `agent_columns_up_to` agents, `held` with crash or pause faults).
py::dict columns(const bpe::Scenario& s, const std::vector<bpe::Row>& rows,
                 int agent_columns_up_to) {
  const auto T = static_cast<py::ssize_t>(rows.size());
  const int n = s.n();
  auto column = [&](auto get) {
    py::array_t<double> a(T);
    auto m = a.mutable_unchecked<1>();
    for (py::ssize_t k = 0; k < T; ++k) m(k) = get(rows[static_cast<std::size_t>(k)]);
    return a;
  };
  py::dict d;
  d["t"] = column([](const bpe::Row& r) { return r.t; });
  d["err_p"] = column([](const bpe::Row& r) { return r.err_p; });
  d["err_v"] = column([](const bpe::Row& r) { return r.err_v; });
  d["track_p"] = column([](const bpe::Row& r) { return r.track_p; });
  d["track_v"] = column([](const bpe::Row& r) { return r.track_v; });
  if (n <= agent_columns_up_to) {
    for (int i = 0; i < n; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const std::string id = std::to_string(i + 1);
      d[py::str("err_p_" + id)] = column([ui](const bpe::Row& r) { return r.err_p_i[ui]; });
      d[py::str("err_v_" + id)] = column([ui](const bpe::Row& r) { return r.err_v_i[ui]; });
      d[py::str("track_p_" + id)] = column([ui](const bpe::Row& r) { return r.track_p_i[ui]; });
      d[py::str("track_v_" + id)] = column([ui](const bpe::Row& r) { return r.track_v_i[ui]; });
    }
  }
  if (bpe::report::has_process_faults(s)) {
    py::array_t<int> a(T);
    auto m = a.mutable_unchecked<1>();
    for (py::ssize_t k = 0; k < T; ++k) m(k) = rows[static_cast<std::size_t>(k)].held;
    d["held"] = a;
  }
  return d;
}

py::dict simulate(const std::variant<std::string, bpe::Scenario>& what,
                  const std::optional<std::string>& time_model, std::optional<double> rate,
                  std::optional<bool> noise, std::optional<std::uint64_t> seed,
                  std::optional<double> duration, int agent_columns_up_to) {
  bpe::Scenario s = std::holds_alternative<std::string>(what)
                        ? bpe::load_scenario(std::get<std::string>(what))
                        : std::get<bpe::Scenario>(what);
  if (time_model) s.time_model = parse_time_model(*time_model);
  if (rate) s.rate_hz = positive("rate", *rate);
  if (noise) s.noise_on = *noise;
  if (seed) s.seed = *seed;
  if (duration) s.duration = positive("duration", *duration);
  bpe::SimResult r;
  {
    py::gil_scoped_release release;
    r = bpe::simulate(s);
  }
  return columns(s, r.rows, agent_columns_up_to);
}

}  // namespace

PYBIND11_MODULE(bpe, m) {
  m.doc() =
      "bpe: bearing-only observers and formation control (Tang et al.). Scenario files, the "
      "in-process simulator and the building blocks of the C++ core. Agents and edges are "
      "0-based, as in the C++ API (files and outputs number agents from 1).";
  m.attr("__version__") = bpe::kVersion;

  // load_scenario raises bpe.ScenarioError("FILE:LINE: problem"), a ValueError.
  static py::exception<bpe::ScenarioError> scenario_error(m, "ScenarioError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const bpe::ScenarioError& e) {
      scenario_error(e.what());
    } catch (const bpe::RunDiverged& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  py::class_<bpe::Graph>(m, "Graph", "undirected graph; edge k = (i, j) oriented from i to j")
      .def(py::init(&make_graph), py::arg("n"), py::arg("edges"))
      .def_property_readonly("num_agents", &bpe::Graph::num_agents)
      .def_property_readonly("num_edges", &bpe::Graph::num_edges)
      .def_property_readonly("edges",
                             [](const bpe::Graph& g) {
                               std::vector<std::pair<int, int>> e;
                               for (const bpe::Edge& x : g.edges()) e.emplace_back(x.i, x.j);
                               return e;
                             })
      .def("incidence", &bpe::Graph::incidence, "H, m x n")
      .def("laplacian", &bpe::Graph::laplacian, py::arg("d"), "L = Hbar^T Hbar, dn x dn")
      .def("connected", &bpe::Graph::connected)
      .def("neighbors", &bpe::Graph::neighbors, py::arg("agent"))
      .def("__repr__", [](const bpe::Graph& g) {
        return "<bpe.Graph n=" + std::to_string(g.num_agents()) +
               " m=" + std::to_string(g.num_edges()) + ">";
      });

  m.def(
      "edge_bearings",
      [](const bpe::Graph& g, const bpe::Vec& p, int d) { return bpe::edge_bearings(g, p, d); },
      py::arg("graph"), py::arg("p"), py::arg("d"), "stacked unit bearings g_k (dm) at p (dn)");
  m.def(
      "bearing_laplacian",
      [](const bpe::Graph& g, const bpe::Vec& p, int d) { return bpe::bearing_laplacian(g, p, d); },
      py::arg("graph"), py::arg("p"), py::arg("d"), "L_B(p), dn x dn");
  m.def(
      "is_infinitesimally_bearing_rigid",
      [](const bpe::Graph& g, const bpe::Vec& p, int d) {
        return bpe::is_infinitesimally_bearing_rigid(g, p, d);
      },
      py::arg("graph"), py::arg("p"), py::arg("d"));
  m.def("lemma3_min_pe_edges", &bpe::lemma3_min_pe_edges, py::arg("n"), py::arg("m"), py::arg("d"),
        "Lemma 3: at least d(n-1) - (d-1)m PE bearings (clamped at 0)");
  m.def(
      "pe_level",
      [](const Eigen::Ref<const Eigen::MatrixXd>& y, double dt, double window) {
        return bpe::pe_level(samples_of(y), dt, window);
      },
      py::arg("samples"), py::arg("dt"), py::arg("window"),
      "PE level of a direction sampled every dt (array T x d)");
  m.def(
      "bpe_level",
      [](const bpe::Graph& g, const Eigen::Ref<const Eigen::MatrixXd>& p, int d, double dt,
         double window) { return bpe::bpe_level(g, samples_of(p), d, dt, window); },
      py::arg("graph"), py::arg("p_samples"), py::arg("d"), py::arg("dt"), py::arg("window"),
      "BPE level of a formation sampled every dt (array T x dn)");
  m.def(
      "pe_edges",
      [](const bpe::Graph& g, const Eigen::Ref<const Eigen::MatrixXd>& p, int d, double dt,
         double window,
         double threshold) { return bpe::pe_edges(g, samples_of(p), d, dt, window, threshold); },
      py::arg("graph"), py::arg("p_samples"), py::arg("d"), py::arg("dt"), py::arg("window"),
      py::arg("threshold") = bpe::kDefaultPeThreshold, "per edge: is its bearing PE");

  py::class_<bpe::RiccatiGains>(m, "RiccatiGains")
      .def(py::init([](double kappa, double m0, double q, double s) {
             return bpe::RiccatiGains{kappa, m0, q, s};
           }),
           py::arg("kappa") = 10.0, py::arg("m0") = 100.0, py::arg("q") = 10.0, py::arg("s") = 0.01)
      .def_readwrite("kappa", &bpe::RiccatiGains::kappa)
      .def_readwrite("m0", &bpe::RiccatiGains::m0)
      .def_readwrite("q", &bpe::RiccatiGains::q)
      .def_readwrite("s", &bpe::RiccatiGains::s);

  py::class_<EdgeObs>(m, "EdgeObserver",
                      "edge Riccati observer of pbar = p_i - p_j (Lemma 2), sampled model")
      .def(py::init<int, const bpe::RiccatiGains&, const bpe::Vec&, const bpe::Vec&>(),
           py::arg("d"), py::arg("gains"), py::arg("pbar0"), py::arg("vbar0"))
      .def("predict", &EdgeObs::predict, py::arg("h"), py::arg("ubar"),
           "propagate over h with the relative input ubar held")
      .def("correct", &EdgeObs::correct, py::arg("g"), py::arg("h"),
           "correct with the unit bearing g at a sample instant")
      .def_property_readonly("pbar", &EdgeObs::pbar)
      .def_property_readonly("vbar", &EdgeObs::vbar)
      .def_property_readonly("x", [](const EdgeObs& o) { return bpe::Vec(o.x()); })
      .def_property_readonly("M", [](const EdgeObs& o) { return bpe::Mat(o.M()); });

  py::class_<DistObs::Innovation>(m, "Innovation", "the distributed observer's b - D p^_a")
      .def(py::init<int>(), py::arg("d"))
      .def("add_edge", &DistObs::Innovation::add_edge, py::arg("sigma"), py::arg("signed_pbar_hat"),
           py::arg("p_hat_j"))
      .def("add_pe_edge", &DistObs::Innovation::add_pe_edge, py::arg("signed_pbar_hat"),
           py::arg("p_hat_j"))
      .def("add_leader_fix", &DistObs::Innovation::add_leader_fix, py::arg("p_1"))
      .def("evaluate", &DistObs::Innovation::evaluate, py::arg("p_hat_a"));

  py::class_<DistObs>(m, "DistributedObserver",
                      "one agent's distributed observer (Theorem 2), sampled model")
      .def(py::init<int, double, double, const bpe::Vec&, const bpe::Vec&>(), py::arg("d"),
           py::arg("kappa_o1"), py::arg("kappa_o2"), py::arg("p_hat0"), py::arg("v_hat0"))
      .def("step", &DistObs::step, py::arg("h"), py::arg("innovation"), py::arg("u"))
      .def_property_readonly("p_hat", [](const DistObs& o) { return bpe::Vec(o.p_hat()); })
      .def_property_readonly("v_hat", [](const DistObs& o) { return bpe::Vec(o.v_hat()); });

  py::class_<bpe::LinkImpairment>(m, "LinkImpairment",
                                  "emulated latency, jitter (s) and loss probability of a link")
      .def_readwrite("latency", &bpe::LinkImpairment::latency)
      .def_readwrite("jitter", &bpe::LinkImpairment::jitter)
      .def_readwrite("loss", &bpe::LinkImpairment::loss);
  py::class_<bpe::NetworkSpec>(m, "NetworkSpec", "the scenario's network: section")
      .def_readwrite("sensing", &bpe::NetworkSpec::sensing)
      .def_readwrite("neighbor", &bpe::NetworkSpec::neighbor);

  py::class_<bpe::Scenario>(m, "Scenario", "a validated scenario (bpe.load_scenario)")
      .def_readonly("name", &bpe::Scenario::name)
      .def_readonly("description", &bpe::Scenario::description)
      .def_readonly("source_path", &bpe::Scenario::source_path)
      .def_readonly("dimension", &bpe::Scenario::d)
      .def_readonly("graph", &bpe::Scenario::graph)
      .def_readonly("leader", &bpe::Scenario::leader)
      .def_readonly("warnings", &bpe::Scenario::warnings)
      .def_property_readonly("n", &bpe::Scenario::n)
      .def_property_readonly("pe_edges", &bpe::Scenario::pe_flags)
      .def_readonly("edge_gains", &bpe::Scenario::edge_gains)
      .def_readwrite("kappa_o1", &bpe::Scenario::kappa_o1)
      .def_readwrite("kappa_o2", &bpe::Scenario::kappa_o2)
      .def_readwrite("rate", &bpe::Scenario::rate_hz)
      .def_readwrite("noise", &bpe::Scenario::noise_on)
      .def_readwrite("duration", &bpe::Scenario::duration)
      .def_readwrite("seed", &bpe::Scenario::seed)
      .def_readwrite("network", &bpe::Scenario::network)
      .def_property(
          "time_model", [](const bpe::Scenario& s) { return time_model_name(s.time_model); },
          [](bpe::Scenario& s, const std::string& v) { s.time_model = parse_time_model(v); })
      .def_property_readonly("bpe_level",
                             [](const bpe::Scenario& s) { return s.analysis.bpe_level; })
      .def("to_yaml", &bpe::to_yaml, "the resolved scenario as YAML that loads back to it")
      .def("__repr__", [](const bpe::Scenario& s) {
        return "<bpe.Scenario " + s.name + " n=" + std::to_string(s.n()) + ">";
      });

  m.def(
      "load_scenario", [](const std::string& path) { return bpe::load_scenario(path); },
      py::arg("path"), "load and validate a scenario file; raises bpe.ScenarioError");
  m.def("simulate", &simulate, py::arg("scenario"), py::arg("time_model") = "sampled",
        py::arg("rate") = py::none(), py::arg("noise") = py::none(), py::arg("seed") = py::none(),
        py::arg("duration") = py::none(), py::arg("agent_columns_up_to") = 64,
        "run a scenario (a path or a bpe.Scenario) in process, as ./bpe sim does; returns a dict "
        "of numpy arrays with the columns of timeseries.csv (t, err_p, err_v, track_p, track_v, "
        "err_p_<i>, ... per agent numbered from 1 up to agent_columns_up_to agents, held with "
        "crash or pause faults). time_model=None keeps the scenario's; noise is True or False.");
}
