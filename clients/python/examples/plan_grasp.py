#!/usr/bin/python3
"""Plans a grasp against a running `decant serve` and prints the plan.

    PYTHONPATH=build/python:clients/python /usr/bin/python3 clients/python/examples/plan_grasp.py \
        --server 127.0.0.1:50051 --scene iiwa14_default --seed 1

Exit status: 0 for a valid plan, 1 when the planner found none (the report says why), 2 when the
call failed (the gRPC status and the server's message are printed).
"""

import argparse
import sys

from decant_client import PlanningClient, PlanningError, pb


def format_pose(pose):
    """A pose on one line: position [m] and orientation quaternion (x, y, z, w)."""
    p, q = pose.position, pose.orientation
    return "position (%.4f, %.4f, %.4f) m, orientation (%.4f, %.4f, %.4f, %.4f)" % (p.x, p.y, p.z, q.x, q.y, q.z,
                                                                                  q.w)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", default="127.0.0.1:50051", help="HOST:PORT of the server (default %(default)s)")
    parser.add_argument("--scene", default="iiwa14_default", help="a shipped scene (default %(default)s)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the query (default %(default)s)")
    parser.add_argument("--max-evaluations", type=int, default=0,
                        help="CMA-ES evaluation budget (default: the planner's)")
    parser.add_argument("--token", default=None, help="bearer token, when the server requires one")
    parser.add_argument("--timeout", type=float, default=60.0, help="gRPC deadline in seconds (default %(default)s)")
    args = parser.parse_args(argv)

    with PlanningClient(args.server, token=args.token, timeout=args.timeout) as client:
        try:
            plan = client.plan_grasp(scene=args.scene, seed=args.seed, max_evaluations=args.max_evaluations or None)
        except PlanningError as error:
            print("grasp planning failed: %s: %s" % (error.code.name, error.details), file=sys.stderr)
            return 2

    report = plan.report
    print("grasp plan for scene %s (seed %d)" % (args.scene, args.seed))
    print("  status: %s (%s)" % (pb.PlanStatus.Name(report.status), report.message))
    print("  evaluations: %d (%d valid), %.1f ms on the server" % (report.statistics.evaluations,
                                                                 report.statistics.valid_evaluations,
                                                                 1e3 * report.seconds))
    if report.status != pb.SUCCESS:
        return 1
    print("  parameters [a1, a2, ratio]: %s" % ", ".join("%.6f" % v for v in plan.parameters))
    print("  score: %.6f" % plan.score)
    print("  grasp pose: %s" % format_pose(plan.grasp_pose))
    print("  pre-grasp pose: %s" % format_pose(plan.pregrasp_pose))
    print("  grasp joints [rad]: %s" % ", ".join("%.4f" % q for q in plan.grasp_joints))
    print("  openings: approach %.4f m, close %.4f m" % (plan.approach_opening, plan.close_opening))
    print("  approach trajectory: %d points over %.2f s" % (len(plan.approach.points),
                                                            plan.approach.points[-1].time_from_start
                                                            if plan.approach.points else 0.0))
    return 0


if __name__ == "__main__":
    sys.exit(main())
