"""Scripted test doubles for skills, in the spirit of py_trees' StatusQueue."""

from __future__ import annotations

from dataclasses import dataclass, field

import py_trees
from py_trees.common import Status

from btuf import SkillRegistry
from skills import load_registry

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING


class Scripted(py_trees.behaviour.Behaviour):
    """Returns the statuses of its script in turn, then the last one forever.

    Logs lifecycle calls in `log` so tests can check what ran and when.
    A script entry may be a callable taking the world dict and returning a status.
    """

    def __init__(self, name, script, log, world, reason=""):
        super().__init__(name)
        self.script, self.log, self.world, self.reason = list(script), log, world, reason
        self.position = 0

    def initialise(self):
        self.log.append(("initialise", self.name))

    def update(self):
        entry = self.script[min(self.position, len(self.script) - 1)]
        self.position += 1
        status = entry(self.world) if callable(entry) else entry
        if isinstance(status, Exception):
            raise status
        self.log.append(("update", self.name, status))
        self.feedback_message = self.reason if status is F else ""
        return status

    def terminate(self, new_status):
        self.log.append(("terminate", self.name, new_status))


@dataclass
class ScriptedSkills:
    """A registry whose every skill plays a script (default: succeed at once)."""

    scripts: dict = field(default_factory=dict)
    reasons: dict = field(default_factory=dict)
    log: list = field(default_factory=list)
    world: dict = field(default_factory=dict)

    def registry(self) -> SkillRegistry:
        registry = load_registry(plugins=False)
        for spec in list(registry):
            registry.implement(spec.id, self._factory, replace=True)
        return registry

    def _factory(self, node_id, spec, context):
        script = self.scripts.get(spec.id, [S])
        return Scripted(spec.name, script, self.log, self.world, self.reasons.get(spec.id, ""))

    def ran(self) -> list[str]:
        return [entry[1] for entry in self.log if entry[0] == "initialise"]
