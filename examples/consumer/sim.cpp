// bpe-consumer-sim SCENARIO: loads a scenario file with the installed bpe::scenario and runs it in
// process with bpe::runtime's simulator; prints the final error norms. Exit 2 on a bad file.
#include <bpe/runtime/simulator.hpp>
#include <bpe/scenario/scenario.hpp>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: bpe-consumer-sim SCENARIO\n");
    return 2;
  }
  bpe::Scenario s;
  try {
    s = bpe::load_scenario(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  const bpe::SimResult r = bpe::simulate(s);
  const bpe::Row& last = r.rows.back();
  std::printf("%s: %zu rows, final err_p %.6g err_v %.6g track_p %.6g\n", s.name.c_str(),
              r.rows.size(), last.err_p, last.err_v, last.track_p);
  return 0;
}
