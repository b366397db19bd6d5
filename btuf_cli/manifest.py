"""`btuf skills`: the skill manifest (DESIGN.md §4) as people and tools read it."""

from __future__ import annotations

import argparse
import json
import sys

from .common import EXIT_OK, registry


def cmd_skills(args: argparse.Namespace) -> int:
    """List every skill the robot knows: its id, kind, the names people say, what it needs and achieves."""
    if args.btcpp_models:
        return _btcpp_models(args.output)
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


def _btcpp_models(output: str | None) -> int:
    """Every skill as a BehaviorTree.CPP `<TreeNodesModel>` (root BTCPP_format="4"), which Groot2 imports."""
    from btuf import models_xml, write_regular_file

    text = models_xml(registry())
    if output is None or output == "-":
        print(text.rstrip("\n"))
    else:
        write_regular_file(output, text.encode("utf-8"))
        print(f"Wrote {output}.", file=sys.stderr)
    return EXIT_OK


def add_commands(commands) -> None:
    skills = commands.add_parser("skills", help="list the skills the robot knows", description=cmd_skills.__doc__)
    skills.add_argument("--json", action="store_true", help='print {"skills": [...]} with every field of the manifest')
    skills.add_argument("--btcpp-models", action="store_true",
                        help="print the skills as a BehaviorTree.CPP v4 models file, for Groot2")
    skills.add_argument("-o", "--output", metavar="FILE", help="with --btcpp-models: write it to FILE")
    skills.set_defaults(func=cmd_skills)
