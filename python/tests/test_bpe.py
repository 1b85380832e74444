"""The Python module against the C++ programs: scenario errors, ./bpe sim's numbers, the blocks."""
import csv
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
import pytest

import bpe

SRC = os.environ.get("BPE_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("BPE_BIN_DIR", os.path.join(SRC, "build", "release", "bin"))
SCENARIOS = os.path.join(SRC, "scenarios")


def test_version():
    out = subprocess.run([os.path.join(BIN, "bpe-sim"), "--version"], capture_output=True,
                         text=True, check=True).stdout
    assert bpe.__version__ in out


def test_load_scenario():
    s = bpe.load_scenario(os.path.join(SCENARIOS, "paper-closed-loop.yaml"))
    assert s.name == "paper-closed-loop"
    assert s.n == 4 and s.dimension == 3
    assert s.graph.edges == [(0, 1), (1, 2), (2, 3), (0, 3)]
    # to_yaml loads back to the same scenario.
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        f.write(s.to_yaml())
    try:
        # The first line names the file it came from.
        again = bpe.load_scenario(f.name).to_yaml()
        assert again.splitlines()[1:] == s.to_yaml().splitlines()[1:]
    finally:
        os.unlink(f.name)


def test_load_scenario_error_is_file_line_problem(tmp_path):
    text = open(os.path.join(SCENARIOS, "paper-decentralized.yaml")).read()
    bad = text.replace("kappa_o1: 10", "kappa_o1: -1")
    assert bad != text
    path = tmp_path / "bad.yaml"
    path.write_text(bad)
    line = bad.splitlines().index("  kappa_o1: -1") + 1
    with pytest.raises(bpe.ScenarioError) as e:
        bpe.load_scenario(str(path))
    # The same message as bpe-sim's (exit 2).
    sim = subprocess.run([os.path.join(BIN, "bpe-sim"), str(path), "--out", str(tmp_path / "o")],
                         capture_output=True, text=True)
    assert sim.returncode == 2
    assert str(e.value) == sim.stderr.strip()
    assert str(e.value).startswith(f"{path}:{line}: ")
    assert isinstance(e.value, ValueError)
    with pytest.raises(bpe.ScenarioError, match="nope.yaml"):
        bpe.load_scenario(str(tmp_path / "nope.yaml"))


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {h: np.array([float(r[k]) for r in body]) for k, h in enumerate(header)}


@pytest.mark.parametrize("options", [
    dict(),
    dict(rate=200.0, noise=False, seed=7, duration=2.0),
])
def test_simulate_equals_bpe_sim_on_the_paper_closed_loop(tmp_path, options):
    path = os.path.join(SCENARIOS, "paper-closed-loop.yaml")
    args = [os.path.join(BIN, "bpe-sim"), path, "--out", str(tmp_path), "--quiet",
            "--time-model", "sampled"]
    if "rate" in options:
        args += ["--rate", str(options["rate"]), "--noise", "on" if options["noise"] else "off",
                 "--seed", str(options["seed"]), "--duration", str(options["duration"])]
    subprocess.run(args, check=True, capture_output=True)
    want = read_csv(tmp_path / "timeseries.csv")
    got = bpe.simulate(path, **options)
    assert list(got) == list(want)
    for k in want:
        # Bit for bit: the CSV's numbers are the shortest text that reads back to the same double.
        assert got[k].dtype == np.float64
        np.testing.assert_array_equal(got[k], want[k], err_msg=k)
    assert got["err_p"][-1] < 0.2 * got["err_p"][0]


def test_simulate_equals_bpe_sim_with_a_crash_and_its_held_column(tmp_path):
    text = open(os.path.join(SCENARIOS, "paper-closed-loop.yaml")).read()
    assert "\nfaults:" not in text
    path = tmp_path / "crash.yaml"
    path.write_text(text + "\nfaults: [{kind: crash, agent: 3, at: 0.5, restart: 1.0}]\n")
    subprocess.run([os.path.join(BIN, "bpe-sim"), str(path), "--out", str(tmp_path / "o"),
                    "--quiet", "--duration", "1.5"], check=True, capture_output=True)
    want = read_csv(tmp_path / "o" / "timeseries.csv")
    got = bpe.simulate(str(path), duration=1.5)
    assert list(got) == list(want) and list(got)[-1] == "held"
    assert got["held"].max() == 1
    for k in want:
        np.testing.assert_array_equal(got[k], want[k], err_msg=k)


def test_simulate_takes_a_scenario_and_checks_its_options():
    s = bpe.load_scenario(os.path.join(SCENARIOS, "paper-decentralized.yaml"))
    a = bpe.simulate(s, duration=1.0, noise=False)
    s.duration = 1.0
    s.noise = False
    b = bpe.simulate(s)
    assert len(a["t"]) == 101
    np.testing.assert_array_equal(a["err_p"], b["err_p"])
    c = bpe.simulate(s, time_model="continuous")
    assert not np.array_equal(a["err_p"], c["err_p"])
    with pytest.raises(ValueError, match="rate must be a number > 0"):
        bpe.simulate(s, rate=-5)
    with pytest.raises(ValueError, match="time_model"):
        bpe.simulate(s, time_model="discrete")


def paper_positions(t):
    r = 2.0 * math.sqrt(2.0)
    s = 0.5 * r * math.sin(2.0 * math.pi * t)
    return np.array([r + s, r + s, 0, 0, r, 0, 0, 0, 0, r, 0, 0], dtype=float)


def test_graph_laplacians_and_levels():
    g = bpe.Graph(4, [(0, 1), (1, 2), (2, 3), (0, 3)])
    assert g.num_agents == 4 and g.num_edges == 4 and g.connected()
    assert g.neighbors(0) == [1, 3]
    H = g.incidence()
    np.testing.assert_array_equal(g.laplacian(1), H.T @ H)
    p = paper_positions(0.0)
    LB = bpe.bearing_laplacian(g, p, 3)
    assert LB.shape == (12, 12)
    np.testing.assert_allclose(LB, LB.T)
    np.testing.assert_allclose(LB @ np.tile([1.0, 0, 0], 4), 0, atol=1e-12)  # translations
    np.testing.assert_allclose(LB @ p, 0, atol=1e-12)                        # and scale
    assert not bpe.is_infinitesimally_bearing_rigid(g, p, 3)
    assert bpe.lemma3_min_pe_edges(4, 4, 3) == 1
    P = np.array([paper_positions(k * 0.01) for k in range(501)])
    g12 = P[:, 0:3] - P[:, 3:6]
    assert bpe.pe_level(g12, 0.01, 1.0) > 1e-3
    pe = bpe.pe_edges(g, P, 3, 0.01, 1.0)
    assert pe == [True, False, False, True]
    assert bpe.bpe_level(g, P, 3, 0.01, 1.0) > 0.0
    still = np.tile(paper_positions(0.0), (501, 1))
    assert bpe.pe_edges(g, still, 3, 0.01, 1.0) == [False] * 4
    with pytest.raises(ValueError):
        bpe.Graph(4, [(0, 0)])


def test_edge_and_distributed_observers_stepped_from_python():
    dt, r, w = 0.01, 2.0 * math.sqrt(2.0), 2.0 * math.pi
    obs = bpe.EdgeObserver(3, bpe.RiccatiGains(), np.zeros(3), np.zeros(3))
    truth = lambda t: paper_positions(t)[0:3] - paper_positions(t)[3:6]
    err0 = np.linalg.norm(obs.pbar - truth(0.0))
    for k in range(1, 1001):
        t = k * dt
        # The input held over the interval: the mean acceleration (exact velocity change).
        a = 0.5 * r * w * (math.cos(w * t) - math.cos(w * (t - dt))) / dt
        obs.predict(dt, np.array([a, a, 0.0]))
        obs.correct(truth(t) / np.linalg.norm(truth(t)), dt)
    assert np.linalg.norm(obs.pbar - truth(10.0)) < 0.01 * err0
    assert obs.M.shape == (6, 6)

    # A distributed observer fed the true relative position and the neighbour's true position
    # over a PE edge converges to the true position of a still agent.
    p_true = np.array([0.0, 2.0, 0.0])
    p_j = np.array([1.0, 1.0, 1.0])
    dist = bpe.DistributedObserver(3, 10.0, 5.0, np.zeros(3), np.zeros(3))
    for _ in range(2000):
        inn = bpe.Innovation(3)
        inn.add_pe_edge(p_true - p_j, p_j)
        dist.step(dt, inn, np.zeros(3))
    # Its error obeys s^2 + kappa_o1 s + kappa_o2 = 0, the slow root -0.53 /s: from 2 at t = 0 to
    # about 1e-4 at t = 20 s.
    assert np.linalg.norm(dist.p_hat - p_true) < 1e-3
    assert np.linalg.norm(dist.v_hat) < 1e-3


def test_network_loss_changes_the_run():
    s = bpe.load_scenario(os.path.join(SCENARIOS, "paper-closed-loop.yaml"))
    clean = bpe.simulate(s, duration=2.0)
    s.network.neighbor.loss = 0.5
    assert s.network.neighbor.loss == 0.5
    lossy = bpe.simulate(s, duration=2.0)
    assert not np.array_equal(clean["err_p"], lossy["err_p"])


def test_sweep_example_quick(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "sweep.png"
    r = subprocess.run([sys.executable, os.path.join(SRC, "examples", "python", "sweep.py"),
                        "--quick", "--out", str(out)], capture_output=True, text=True,
                       env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    assert "loss 0.50" in r.stdout
    assert out.stat().st_size > 1000
