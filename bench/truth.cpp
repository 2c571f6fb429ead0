// bench_truth: the LSC against the truth with more seeds and the full table
// (tests/lsc_truth/README.md; bench/README.md, "bench_truth"). The same
// harness as the ctest version (lsc_truth), with bench defaults: seeds 1-30,
// both objectives, results under bench/results/truth/.
#include <filesystem>

#include "truth_cli.h"

int main(int argc, char **argv) {
  lsc::truth::TruthCliDefaults d;
  d.seeds = "1-30";
  d.configs = "default=|lights=--lsc-objective lights";
  d.work = (std::filesystem::path(__FILE__).parent_path() / "results" / "truth").string();
  d.table = true;
  return lsc::truth::TruthCli(argc, argv, d);
}
