// The command line shared by lsc_truth (the ctest version, truth_main.cpp)
// and bench_truth (bench/truth.cpp): the same harness with other defaults.
// `--help` lists the options; README.md beside this file says what it does.
#pragma once
#include <string>

namespace lsc::truth {

struct TruthCliDefaults {
  std::string seeds = "1-10";
  std::string configs = "default=";
  std::string work = "lsc_truth";  // ground-truth cache, runs, results
  bool table = false;              // print the full table after the runs
};

// Returns the exit code: 0 pass, 1 failure, 77 only known failures, 2 bad arguments.
int TruthCli(int argc, char **argv, const TruthCliDefaults &defaults);

}  // namespace lsc::truth
