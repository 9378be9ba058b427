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

/// `decant bench cmaes ...`: evaluations to f < 1e-8 on the standard test functions; returns the exit code.
int runCmaesBench(const std::vector<std::string>& args, std::ostream& out);
/// `decant bench experience ...`: warm-start search latency and poisoning overhead; returns the exit code.
int runExperienceBench(const std::vector<std::string>& args, std::ostream& out);
/// `decant bench warmstart ...`: evaluations to 95 % of the best score, cold versus warm; returns the exit code.
int runWarmstartBench(const std::vector<std::string>& args, std::ostream& out);

/// `decant bench planners ...`: valid rate and time of every planner on random situations; returns the exit code.
int runPlannersBench(const std::vector<std::string>& args, std::ostream& out);
/// `decant bench tactile ...`: mass estimation, reactive grasping, rigidity and tactile servo; returns the exit code.
int runTactileBench(const std::vector<std::string>& args, std::ostream& out);
/// `decant bench success`: the whole pouring procedure on random simulated scenes (seed 001 Table 3).
int runSuccessBench(const std::vector<std::string>& args, std::ostream& out);
/// `decant bench flow`: shaking skills (seed 001 Table 2), skill selection, phi learning and accuracy in simulation.
int runFlowBench(const std::vector<std::string>& args, std::ostream& out);
/// `decant bench service`: concurrent gRPC clients against a loopback server (issue 7 §3).
int runServiceBench(const std::vector<std::string>& args, std::ostream& out);

}  // namespace decant::bench
