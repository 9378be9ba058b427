"""decant_client: a Python client of the decant planning service (see client.py and ../README.md)."""

from decant_client.client import (
    PlanningClient,
    PlanningError,
    held_situation,
    pb,
    plan_options,
    situation,
)

__all__ = ["PlanningClient", "PlanningError", "held_situation", "pb", "plan_options", "situation"]
