"""`Applied`: what applying edits gives back, the new tree and what to tell the operator.

A module of its own so that guided edits (`edits`) and expert edits
(`expert`) share it without importing each other.
"""

from __future__ import annotations

from dataclasses import dataclass

from .model import Tree

__all__ = ["Applied"]


@dataclass(frozen=True, slots=True)
class Applied:
    tree: Tree
    messages: tuple[str, ...]

    @property
    def message(self) -> str:
        return " ".join(self.messages)
