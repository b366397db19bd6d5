"""`btuf parse` and `btuf grammar`: what a phrase means, and the language written out for recognisers."""

from __future__ import annotations

import argparse
import json

from btuf import files

from .common import EXIT_NOT_UNDERSTOOD, EXIT_OK, add_store_option, registry, store


def cmd_parse(args: argparse.Namespace) -> int:
    """Show what BTUF understands in a phrase, as DESIGN.md §6 intents."""
    from dialogue.language.understanding import Understanding

    skills = registry()
    tree = files.load(args.tree, skills) if args.tree else None
    result = Understanding(skills, store(args.store).names()).parse(args.text, tree)
    if args.json:
        print(json.dumps(result.to_json()))
    elif result.understood:
        for intent in result.intents:
            print(json.dumps(intent))
    else:
        print(result.question or result.problem or "Not understood. Try: " + "; ".join(result.suggestions[:3]))
    return EXIT_OK if result.understood else EXIT_NOT_UNDERSTOOD


def cmd_grammar(args: argparse.Namespace) -> int:
    """Print the grammar with its slots filled: as JSGF (for PocketSphinx) or as a phrase list (for Vosk)."""
    from dialogue.language.understanding import Understanding

    grammar = Understanding(registry(), store(args.store).names()).grammar
    if args.phrases:
        print(json.dumps([*grammar.sentences(), "[unk]"]))
    elif args.words:
        print("\n".join(sorted(grammar.words())))
    else:
        print(grammar.to_jsgf(), end="")
    return EXIT_OK


def add_commands(commands) -> None:
    parse = commands.add_parser("parse", help="show what a phrase means", description=cmd_parse.__doc__,
                                epilog="Exit status 3 when the phrase is not understood.")
    parse.add_argument("text", help="the phrase, in quotes")
    parse.add_argument("--tree", help="the current tree, so names can be resolved against it")
    add_store_option(parse)
    parse.add_argument("--json", action="store_true", help="print one JSON object (DESIGN.md §6)")
    parse.set_defaults(func=cmd_parse)

    grammar = commands.add_parser("grammar", help="print the grammar as JSGF or a phrase list", description=cmd_grammar.__doc__)
    kind = grammar.add_mutually_exclusive_group()
    kind.add_argument("--jsgf", action="store_true", help="JSGF with every slot written out (the default)")
    kind.add_argument("--phrases", action="store_true", help="a JSON list of sentences plus [unk], for Vosk")
    kind.add_argument("--words", action="store_true", help="every word the grammar uses, one per line")
    add_store_option(grammar)
    grammar.set_defaults(func=cmd_grammar)
