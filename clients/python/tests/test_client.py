#!/usr/bin/python3
"""The Python client against a real `decant serve` on a free loopback port (ctest: python.client).

    /usr/bin/python3 clients/python/tests/test_client.py --decant build/bin/decant

with PYTHONPATH=build/python:clients/python and DECANT_MODEL_DIR=models (ctest sets both). The
server runs with a fresh SQLite store in a temporary directory and is terminated at the end, also
when a test or the set-up fails.
"""

import math
import os
import re
import subprocess
import sys
import tempfile
import time
import unittest

import grpc

from decant_client import PlanningClient, PlanningError, pb, situation

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLE = os.path.join(HERE, "..", "examples", "plan_grasp.py")
DECANT = os.environ.get("DECANT_CLI", "")

SCENE = "iiwa14_default"
#: A small CMA-ES budget: a plan in well under a second on this scene, still a valid one.
BUDGET = 300
#: How long the server may take to load the models and bind.
STARTUP_SECONDS = 30.0
#: Every call's gRPC deadline in the tests (a hang fails the test instead of the ctest timeout).
CALL_TIMEOUT = 30.0


def start_server(directory):
    """Starts `decant serve` on 127.0.0.1:0 with a store in `directory`; returns (process, address)."""
    log_path = os.path.join(directory, "serve.log")
    log = open(log_path, "w")
    process = subprocess.Popen(
        [DECANT, "serve", "--listen", "127.0.0.1:0", "--store", os.path.join(directory, "store.sqlite")],
        stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    log.close()
    deadline = time.monotonic() + STARTUP_SECONDS
    while time.monotonic() < deadline:
        with open(log_path) as f:
            match = re.search(r"decant serve: listening on (\S+:\d+)", f.read())
        if match:
            return process, match.group(1)
        if process.poll() is not None:
            break
        time.sleep(0.05)
    stop_server(process)
    with open(log_path) as f:
        raise RuntimeError("decant serve did not start listening:\n" + f.read())


def stop_server(process):
    """SIGTERM, then SIGKILL after 10 s; returns the exit code."""
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    return process.returncode


class PlanningClientTest(unittest.TestCase):
    """Every client call over loopback gRPC against one server process."""

    @classmethod
    def setUpClass(cls):
        if not DECANT or not os.access(DECANT, os.X_OK):
            raise RuntimeError("the decant executable is needed: --decant PATH or DECANT_CLI (got '%s')" % DECANT)
        # Cleanups run in reverse order, also when set-up fails after registering them.
        directory = tempfile.TemporaryDirectory(prefix="decant_python_client_")
        cls.addClassCleanup(directory.cleanup)
        cls.directory = directory.name
        cls.server, cls.address = start_server(cls.directory)
        cls.addClassCleanup(stop_server, cls.server)
        cls.client = PlanningClient(cls.address, timeout=CALL_TIMEOUT)
        cls.addClassCleanup(cls.client.close)

    def plan(self, seed, **options):
        """A grasp on the shipped scene with the small budget."""
        return self.client.plan_grasp(scene=SCENE, seed=seed, max_evaluations=BUDGET, **options)

    def test_health(self):
        health = self.client.health()
        self.assertEqual(health.status, "SERVING")
        self.assertTrue(health.version)
        self.assertGreaterEqual(health.uptime_seconds, 0.0)

    def test_list_robots_includes_iiwa14_and_its_scene(self):
        robots = self.client.list_robots()
        by_name = {r.name: r for r in robots.robots}
        self.assertIn("iiwa14", by_name)
        iiwa = by_name["iiwa14"]
        self.assertEqual(len(iiwa.joint_names), 7)
        self.assertEqual(len(iiwa.lower_limits), 7)
        for lo, hi in zip(iiwa.lower_limits, iiwa.upper_limits):
            self.assertLess(lo, hi)
        self.assertLess(iiwa.gripper_min_opening, iiwa.gripper_max_opening)
        self.assertIn(SCENE, robots.scenes)

    def test_list_containers(self):
        containers = self.client.list_containers()
        by_name = {c.name: c for c in containers.containers}
        self.assertEqual(by_name["cup_wide"].role, "source")
        self.assertTrue(by_name["cup_wide"].graspable)
        self.assertEqual(by_name["receiver_bowl"].role, "receiver")
        self.assertIn("rice", containers.materials)

    def test_plan_grasp_gives_a_valid_plan(self):
        plan = self.plan(seed=7)
        report = plan.report
        self.assertEqual(report.status, pb.SUCCESS, report.message)
        self.assertEqual(len(plan.parameters), 3)
        self.assertTrue(all(math.isfinite(v) for v in plan.parameters))
        self.assertTrue(math.isfinite(plan.score))
        # The budget bounds CMA-ES; the random start's tries come on top.
        statistics = report.statistics
        self.assertGreater(statistics.evaluations, statistics.random_tries)
        self.assertLessEqual(statistics.evaluations - statistics.random_tries, BUDGET)
        self.assertGreater(statistics.valid_evaluations, 0)
        # The joints are the arm's, within its limits.
        iiwa = next(r for r in self.client.list_robots().robots if r.name == "iiwa14")
        for joints in (plan.grasp_joints, plan.pregrasp_joints):
            self.assertEqual(len(joints), 7)
            for q, lo, hi in zip(joints, iiwa.lower_limits, iiwa.upper_limits):
                self.assertTrue(lo - 1e-9 <= q <= hi + 1e-9, (q, lo, hi))
        q = plan.grasp_pose.orientation
        self.assertAlmostEqual(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, places=6)
        self.assertGreater(plan.approach_opening, plan.close_opening)
        self.assertGreaterEqual(len(plan.approach.points), 2)

    def test_same_seed_gives_the_same_plan(self):
        # Without the store, so that outcomes reported by other tests cannot warm-start one query.
        first = self.plan(seed=11, use_store=False)
        second = self.plan(seed=11, use_store=False)
        other = self.plan(seed=12, use_store=False)
        for plan in (first, second, other):
            self.assertEqual(plan.report.status, pb.SUCCESS, plan.report.message)
        self.assertEqual(list(first.parameters), list(second.parameters))
        self.assertEqual(first.score, second.score)
        self.assertEqual(list(first.grasp_joints), list(second.grasp_joints))
        self.assertNotEqual(list(first.parameters), list(other.parameters))

    def test_nan_joint_is_invalid_argument_naming_the_field(self):
        robot = next(r for r in self.client.list_robots().robots if r.name == "iiwa14")
        joints = [0.0, float("nan"), 0.0, -1.2, 0.0, 1.0, 0.0]
        bad = situation(SCENE, joint_positions=joints, gripper_opening=robot.gripper_max_opening)
        with self.assertRaises(PlanningError) as caught:
            self.client.plan_grasp(situation=bad, seed=1, max_evaluations=BUDGET)
        error = caught.exception
        self.assertEqual(error.code, grpc.StatusCode.INVALID_ARGUMENT)
        self.assertEqual(error.method, "PlanGrasp")
        self.assertIn("situation.robot_state.joint_positions[1]", error.details)
        self.assertIn("finite", error.details)

    def test_out_of_range_budget_is_invalid_argument(self):
        with self.assertRaises(PlanningError) as caught:
            self.client.plan_grasp(scene=SCENE, seed=1, max_evaluations=10**9)
        self.assertEqual(caught.exception.code, grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("options.budget.max_evaluations", caught.exception.details)

    def test_plan_pour_location_after_a_grasp(self):
        grasp = self.plan(seed=5)
        self.assertEqual(grasp.report.status, pb.SUCCESS, grasp.report.message)
        pour = self.client.plan_pour_location(scene=SCENE, grasp=grasp, seed=5, max_evaluations=BUDGET)
        self.assertEqual(pour.report.status, pb.SUCCESS, pour.report.message)
        self.assertEqual(len(pour.parameters), 3)
        self.assertEqual(len(pour.pour_joints), 7)
        # A pour query without a held source names the missing field.
        with self.assertRaises(PlanningError) as caught:
            self.client.plan_pour_location(scene=SCENE, seed=5, max_evaluations=BUDGET)
        self.assertEqual(caught.exception.code, grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("situation.source_in_tool", caught.exception.details)

    def test_report_outcome_is_stored_and_counted(self):
        grasp = self.plan(seed=3)
        self.assertEqual(grasp.report.status, pb.SUCCESS, grasp.report.message)
        before = self.client.stats().store_entries
        stored = self.client.report_outcome("grasp", grasp.parameters, True, scene=SCENE, score=grasp.score)
        self.assertGreater(stored.experience_id, 0)
        self.assertFalse(stored.poison)
        stats = self.client.stats()
        self.assertEqual(stats.store_entries, before + 1)
        self.assertGreaterEqual(stats.calls["PlanGrasp"].requests, 1)
        self.assertGreaterEqual(stats.calls["ReportOutcome"].requests, 1)
        self.assertGreater(stats.worker_threads, 0)

    def test_example_script_plans_a_grasp(self):
        result = subprocess.run(
            [sys.executable, EXAMPLE, "--server", self.address, "--scene", SCENE, "--seed", "4", "--max-evaluations",
             str(BUDGET)], capture_output=True, text=True, timeout=60, env=os.environ.copy())
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        self.assertIn("status: SUCCESS", result.stdout)
        self.assertRegex(result.stdout, r"parameters \[a1, a2, ratio\]: \S+, \S+, \S+")
        self.assertIn("grasp joints [rad]:", result.stdout)

    def test_example_script_reports_an_unknown_scene(self):
        result = subprocess.run(
            [sys.executable, EXAMPLE, "--server", self.address, "--scene", "no_such_scene"], capture_output=True,
            text=True, timeout=60, env=os.environ.copy())
        self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
        self.assertIn("INVALID_ARGUMENT", result.stderr)
        self.assertIn("situation.scene", result.stderr)


def main():
    global DECANT
    argv = list(sys.argv)
    if "--decant" in argv:
        i = argv.index("--decant")
        DECANT = argv[i + 1]
        del argv[i:i + 2]
    unittest.main(argv=argv, verbosity=2)


if __name__ == "__main__":
    main()
