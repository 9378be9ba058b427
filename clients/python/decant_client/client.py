"""A Python client of the decant planning service (proto/decant/v1/planning.proto).

Runs under Debian's /usr/bin/python3 with python3-grpcio and python3-protobuf, with the stubs the
build generates (build/python/decant/v1/planning_pb2*.py) on PYTHONPATH; see ../README.md.

Every method sends one call and returns the response message of the .proto unchanged (for
example PlanGraspResponse, with .report.status, .parameters, .grasp_pose ...). A call the server
answers with a non-OK gRPC status raises PlanningError, which carries the status code and the
server's details (for INVALID_ARGUMENT: "argument 'FIELD.PATH': REASON"). Expected planning
outcomes (infeasible, timed out) are not errors: the call returns and report.status says how the
query ended.
"""

import grpc

from decant.v1 import planning_pb2
from decant.v1 import planning_pb2_grpc

#: The response messages' module, for building requests and reading enums (pb.SUCCESS, ...).
pb = planning_pb2


class PlanningError(Exception):
    """A call answered with a non-OK gRPC status (or that never reached the server)."""

    def __init__(self, method, code, details):
        #: The call, e.g. "PlanGrasp".
        self.method = method
        #: The grpc.StatusCode, e.g. grpc.StatusCode.INVALID_ARGUMENT.
        self.code = code
        #: The server's message, e.g. "argument 'situation.robot_state.joint_positions[1]': must be finite".
        self.details = details
        super().__init__("%s failed with %s: %s" % (method, code.name, details))


def situation(scene=None, joint_positions=None, gripper_opening=None, source_in_tool=None):
    """A Situation: a shipped scene (ListRobots().scenes) with optional overrides.

    joint_positions: the arm's joints in ListRobots order; gripper_opening [m] (None: open, as
    the scene starts); source_in_tool: a Pose when the source is held.
    """
    message = pb.Situation()
    if scene:
        message.scene = scene
    if joint_positions is not None:
        message.robot_state.joint_positions.extend(float(q) for q in joint_positions)
    if gripper_opening is not None:
        message.robot_state.gripper_opening = float(gripper_opening)
    if source_in_tool is not None:
        message.source_in_tool.CopyFrom(source_in_tool)
    return message


def held_situation(scene, grasp):
    """The situation after executing a grasp plan: the robot at the grasp joints, the gripper
    closed, the source held (source_in_tool) -- what PlanPourLocation and PlanRegrasp expect.

    grasp: a PlanGraspResponse for `scene` (a Situation or a scene name).
    """
    base = scene if isinstance(scene, pb.Situation) else situation(scene)
    message = pb.Situation()
    message.CopyFrom(base)
    message.robot_state.Clear()
    message.robot_state.joint_positions.extend(grasp.grasp_joints)
    message.robot_state.gripper_opening = grasp.close_opening
    message.source_in_tool.CopyFrom(grasp.source_in_tool)
    return message


def plan_options(seed=0, max_evaluations=None, deadline_seconds=None, use_store=None, polish=False,
                 parameters=None):
    """PlanOptions: the seed, the budget, whether to use the experience store (None: the server's
    default, true), the NLopt polish, and named planner parameters {name: value}."""
    options = pb.PlanOptions(seed=int(seed), polish=bool(polish))
    if max_evaluations:
        options.budget.max_evaluations = int(max_evaluations)
    if deadline_seconds:
        options.budget.deadline_seconds = float(deadline_seconds)
    if use_store is not None:
        options.use_store = bool(use_store)
    for name, value in (parameters or {}).items():
        options.parameters[name] = float(value)
    return options


class PlanningClient:
    """A connection to a decant planning server (`decant serve`).

    address: "host:port"; token: the server's bearer token, when it requires one; timeout: the
    gRPC deadline of every call in seconds (None: no deadline; the server then applies its
    default planning deadline); root_certificates: PEM bytes of the CA to trust for a TLS server
    (None: a plain-text channel, as for a loopback server).
    """

    def __init__(self, address, token=None, timeout=None, root_certificates=None):
        self.address = address
        self.timeout = timeout
        self._metadata = (("authorization", "Bearer " + token),) if token else None
        if root_certificates is not None:
            credentials = grpc.ssl_channel_credentials(root_certificates=root_certificates)
            self._channel = grpc.secure_channel(address, credentials)
        else:
            self._channel = grpc.insecure_channel(address)
        self._stub = planning_pb2_grpc.PlanningServiceStub(self._channel)

    def close(self):
        """Closes the channel."""
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def _call(self, method, request, timeout=None):
        """Sends one unary call; raises PlanningError for a non-OK status."""
        try:
            return getattr(self._stub, method)(request, timeout=self.timeout if timeout is None else timeout,
                                               metadata=self._metadata)
        except grpc.RpcError as error:
            raise PlanningError(method, error.code(), error.details()) from None

    # Service information.

    def health(self, timeout=None):
        """HealthResponse: status ("SERVING"), version, uptime_seconds."""
        return self._call("Health", pb.HealthRequest(), timeout)

    def list_robots(self, timeout=None):
        """ListRobotsResponse: robots (name, joint_names, limits, gripper range) and shipped scenes."""
        return self._call("ListRobots", pb.ListRobotsRequest(), timeout)

    def list_containers(self, timeout=None):
        """ListContainersResponse: containers (name, role, graspable, ...) and materials."""
        return self._call("ListContainers", pb.ListContainersRequest(), timeout)

    def stats(self, timeout=None):
        """StatsResponse: per-call counts and latencies, in-flight calls, store size, workers."""
        return self._call("Stats", pb.StatsRequest(), timeout)

    # Planning.

    def plan_grasp(self, scene=None, seed=0, max_evaluations=None, situation=None, deadline_seconds=None,
                   use_store=None, polish=False, parameters=None, timeout=None):
        """PlanGraspResponse for a shipped scene (or an explicit Situation): report, parameters
        [a1, a2, ratio], grasp and pre-grasp poses and joints, openings, source_in_tool, approach."""
        request = pb.PlanGraspRequest(
            situation=_situation_of(scene, situation),
            options=plan_options(seed, max_evaluations, deadline_seconds, use_store, polish, parameters))
        return self._call("PlanGrasp", request, timeout)

    def plan_pour_location(self, scene=None, seed=0, max_evaluations=None, situation=None, grasp=None,
                           deadline_seconds=None, use_store=None, polish=False, parameters=None, timeout=None):
        """PlanPourLocationResponse for a held source: give either a Situation with
        source_in_tool set, or the scene and the PlanGraspResponse whose grasp was executed."""
        if grasp is not None:
            situation = held_situation(situation if situation is not None else scene, grasp)
        request = pb.PlanPourLocationRequest(
            situation=_situation_of(scene, situation),
            options=plan_options(seed, max_evaluations, deadline_seconds, use_store, polish, parameters))
        return self._call("PlanPourLocation", request, timeout)

    def report_outcome(self, planner, parameters, success, scene=None, situation=None, score=0.0, stage="",
                       reason="", path=None, timeout=None):
        """ReportOutcomeResponse (experience_id, poison) after executing a plan of `planner`
        ("grasp", "pour", "regrasp" or "path") in the situation it was made in. A success
        warm-starts later queries; a failure at `stage` poisons the planner's parameters."""
        request = pb.ReportOutcomeRequest(
            planner=planner, situation=_situation_of(scene, situation), parameters=[float(p) for p in parameters],
            score=float(score), success=bool(success), stage=stage, reason=reason)
        if path is not None:
            request.path.CopyFrom(path)
        return self._call("ReportOutcome", request, timeout)


def _situation_of(scene, explicit):
    """The explicit Situation when given, else the scene's."""
    if explicit is not None:
        return explicit
    return situation(scene)
