// lsc_truth: the LSC tested against the truth, the ctest version (README.md;
// tests/CMakeLists.txt passes the work directory, seeds and configurations).
#include "truth_cli.h"

int main(int argc, char **argv) { return lsc::truth::TruthCli(argc, argv, {}); }
