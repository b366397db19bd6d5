"""`btuf skills`: the skill manifest (DESIGN.md §4) as people and tools read it."""

from __future__ import annotations

import argparse
import json

from .common import EXIT_OK, registry


def cmd_skills(args: argparse.Namespace) -> int:
    """List every skill the robot knows: its id, kind, the names people say, what it needs and achieves."""
    skills = list(registry())
    if args.json:
        print(json.dumps({"skills": [spec.to_json() for spec in skills]}))
        return EXIT_OK
    for kind in ("action", "condition"):
        print(f"{kind.capitalize()}s:")
        for spec in (s for s in skills if s.kind.value == kind):
            print(f"  {spec.id} — {spec.description}" if spec.description else f"  {spec.id}")
            print(f"      said as: {', '.join(spec.spoken)}")
            if spec.needs:
                print(f"      needs: {', '.join(spec.needs)}")
            if spec.achieves:
                print(f"      achieves: {', '.join(spec.achieves)}")
    return EXIT_OK


def add_commands(commands) -> None:
    skills = commands.add_parser("skills", help="list the skills the robot knows", description=cmd_skills.__doc__)
    skills.add_argument("--json", action="store_true", help='print {"skills": [...]} with every field of the manifest')
    skills.set_defaults(func=cmd_skills)
