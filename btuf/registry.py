"""The skill registry: one manifest of every skill, read by everything else.

A `SkillSpec` says what a skill is (id, action or condition, the names people
say, what it needs and what it achieves). A factory — bound to the spec by
whoever implements the skill — builds the py_trees behaviour. The core
validates trees against the specs and builds through the factories; it
never imports an implementation (those live in `skills/`).

As in BehaviorTree.CPP's factory, an id is registered once: a plugin may add
skills but never silently replace one (`DuplicateSkill`), and a skill gets
one implementation unless a test double replaces it on purpose.
`unimplemented()` names the skills nothing can run yet, so a loader can
refuse them before any tree runs (`MissingImplementation`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Callable, Iterable, Iterator, Mapping

from rapidfuzz import fuzz, process

from .errors import BTUFError, RunError, UnknownSkill

__all__ = ["SkillKind", "SkillSpec", "Lexicon", "SkillRegistry", "BehaviourFactory", "DuplicateSkill", "MissingImplementation"]

# factory(node_id, spec, context) -> py_trees.behaviour.Behaviour
BehaviourFactory = Callable[[str, "SkillSpec", Any], Any]


class DuplicateSkill(BTUFError):
    """A skill id registered twice, or a second implementation bound to one skill."""

    def __init__(self, message: str, skill_id: str) -> None:
        super().__init__(message)
        self.skill_id = skill_id


class MissingImplementation(BTUFError):
    """Skills in the manifest that no code implements."""

    def __init__(self, message: str, skill_ids: tuple[str, ...]) -> None:
        super().__init__(message)
        self.skill_ids = skill_ids


class SkillKind(str, Enum):
    ACTION = "action"
    CONDITION = "condition"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True, slots=True)
class Lexicon:
    """How people talk about one skill, beyond its spoken names (skills/library.yaml explains each field)."""

    verbs: tuple[str, ...] = ()
    nouns: tuple[str, ...] = ()
    acts_on: str = ""
    about: str = ""
    holds: tuple[str, ...] = ()
    fails: tuple[str, ...] = ()
    holds_alone: tuple[str, ...] = ()
    fails_alone: tuple[str, ...] = ()


def _texts(where: str, key: str, value: Any) -> tuple[str, ...]:
    if value is None:
        return ()
    if isinstance(value, str):
        value = (value,)
    if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
        raise BTUFError(f"{where}: '{key}' must be a list of text")
    return tuple(" ".join(v.lower().split()) for v in value)


def _lexicon(skill_id: str, data: Any) -> Lexicon:
    if data is None:
        return Lexicon()
    if not isinstance(data, Mapping):
        raise BTUFError(f"Skill {skill_id}: 'lexicon' must be a mapping")
    unknown = set(data) - set(Lexicon.__slots__)
    if unknown:
        raise BTUFError(f"Skill {skill_id}: the lexicon has no field '{sorted(map(str, unknown))[0]}'")
    where = f"Skill {skill_id}"
    words = {key: _texts(where, key, data.get(key)) for key in ("verbs", "nouns", "holds", "fails", "holds_alone", "fails_alone")}
    return Lexicon(**words, acts_on=str(data.get("acts_on") or ""), about=str(data.get("about") or ""))


@dataclass(frozen=True, slots=True)
class SkillSpec:
    """What the rest of BTUF knows about one skill."""

    id: str
    kind: SkillKind
    name: str
    spoken: tuple[str, ...] = ()
    description: str = ""
    needs: tuple[str, ...] = ()
    achieves: tuple[str, ...] = ()
    lexicon: Lexicon = Lexicon()

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> "SkillSpec":
        """Build a spec from one entry of a manifest file; errors name the entry."""
        skill_id = data.get("id")
        if not isinstance(skill_id, str) or not skill_id.isidentifier():
            raise BTUFError(f"A skill entry has no valid 'id': {dict(data)!r}")
        try:
            kind = SkillKind(data.get("kind"))
        except ValueError:
            raise BTUFError(f"Skill {skill_id}: 'kind' must be 'action' or 'condition'") from None

        def strings(key: str) -> tuple[str, ...]:
            value = data.get(key, ())
            if isinstance(value, str):
                value = (value,)
            if not all(isinstance(v, str) for v in value):
                raise BTUFError(f"Skill {skill_id}: '{key}' must be a list of text")
            return tuple(value)

        spoken = strings("spoken")
        name = data.get("name") or (spoken[0] if spoken else skill_id)
        return cls(
            id=skill_id,
            kind=kind,
            name=str(name),
            spoken=spoken or (str(name),),
            description=str(data.get("description", "")),
            needs=strings("needs"),
            achieves=strings("achieves"),
            lexicon=_lexicon(skill_id, data.get("lexicon")),
        )

    def to_json(self) -> dict[str, Any]:
        """The manifest entry as `btuf skills --json` prints it."""
        return {"id": self.id, "kind": self.kind.value, "name": self.name, "spoken": list(self.spoken),
                "description": self.description, "needs": list(self.needs), "achieves": list(self.achieves),
                "lexicon": {k: (list(v) if isinstance(v, tuple) else v) for k in Lexicon.__slots__
                            if (v := getattr(self.lexicon, k))}}


@dataclass
class SkillRegistry:
    """Specs by id, plus the factories that build their behaviours."""

    _specs: dict[str, SkillSpec] = field(default_factory=dict)
    _factories: dict[str, BehaviourFactory] = field(default_factory=dict)
    # What tasks are about ("object", "obstacle", "arm") and the words people use for each.
    things: dict[str, tuple[str, ...]] = field(default_factory=dict)

    def add_things(self, things: Mapping[str, Any]) -> None:
        """More words for what tasks are about; a plug-in may add its own things or words."""
        if not isinstance(things, Mapping):
            raise BTUFError("'things' must map each thing to the words people use for it")
        for thing, words in things.items():
            known = self.things.get(str(thing), ())
            self.things[str(thing)] = tuple(dict.fromkeys((*known, *_texts(f"Thing {thing}", "words", words))))

    @classmethod
    def from_manifest(cls, entries: Iterable[Mapping[str, Any]]) -> "SkillRegistry":
        registry = cls()
        for entry in entries:
            registry.register(SkillSpec.from_mapping(entry))
        return registry

    def register(self, spec: SkillSpec, factory: BehaviourFactory | None = None) -> None:
        """Add a new skill, with its implementation if given; an id already registered is refused."""
        existing = self._specs.get(spec.id)
        if existing is not None:
            raise DuplicateSkill(f"The skill {spec.id} is already registered (as a {existing.kind}); "
                                 "a skill package may add skills but not replace one.", spec.id)
        self._specs[spec.id] = spec
        if factory is not None:
            self._factories[spec.id] = factory

    def implement(self, skill_id: str, factory: BehaviourFactory, *, replace: bool = False) -> None:
        """Bind the code that builds a registered skill's behaviour; a second binding needs `replace=True`."""
        self.spec(skill_id)
        if skill_id in self._factories and not replace:
            raise DuplicateSkill(f"The skill {skill_id} already has an implementation.", skill_id)
        self._factories[skill_id] = factory

    def unimplemented(self) -> tuple[str, ...]:
        """Ids of the registered skills with no implementation bound, in manifest order."""
        return tuple(s.id for s in self if s.id not in self._factories)

    def __contains__(self, skill_id: object) -> bool:
        return skill_id in self._specs

    def __iter__(self) -> Iterator[SkillSpec]:
        return iter(self._specs.values())

    def __len__(self) -> int:
        return len(self._specs)

    def actions(self) -> list[SkillSpec]:
        return [s for s in self if s.kind is SkillKind.ACTION]

    def conditions(self) -> list[SkillSpec]:
        return [s for s in self if s.kind is SkillKind.CONDITION]

    def spec(self, skill_id: str) -> SkillSpec:
        try:
            return self._specs[skill_id]
        except KeyError:
            suggestions = self.suggest(skill_id)
            hint = f" Did you mean {suggestions[0]}?" if suggestions else ""
            raise UnknownSkill(f"There is no skill called '{skill_id}'.{hint}", skill_id, suggestions) from None

    def name(self, skill_id: str | None) -> str:
        """The name people see and say; falls back to the id for unknown skills."""
        spec = self._specs.get(skill_id or "")
        return spec.name if spec else str(skill_id)

    def suggest(self, text: str, limit: int = 3) -> tuple[str, ...]:
        """Ids close to `text` (an id or a spoken name), best first."""
        choices = {s.id: f"{s.id} {' '.join(s.spoken)}".lower() for s in self}
        matches = process.extract(str(text).lower(), choices, scorer=fuzz.WRatio, limit=limit, score_cutoff=60)
        return tuple(key for _choice, _score, key in matches)

    def create(self, skill_id: str, node_id: str, context: Any = None) -> Any:
        """Build the behaviour for one leaf through the skill's factory."""
        spec = self.spec(skill_id)
        factory = self._factories.get(skill_id)
        if factory is None:
            raise RunError(f"The skill '{spec.name}' ({skill_id}) has no implementation to run.")
        return factory(node_id, spec, context)
