#pragma once
// Entry points of the `decant bench` subcommands (one file each under benchmarks/).

#include <ostream>
#include <string>
#include <vector>

namespace decant::bench {

/// `decant bench ik ...`: the TRAC-IK protocol for decant and KDL; returns the exit code.
int runIkBench(const std::vector<std::string>& args, std::ostream& out);
/// `decant bench collision ...`: FCL and Bullet full-state checks and their agreement; returns the exit code.
int runCollisionBench(const std::vector<std::string>& args, std::ostream& out);

}  // namespace decant::bench
