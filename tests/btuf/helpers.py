"""Small readers for assertions: what the operator would see of a tree."""

from btuf.guided import all_steps, behaviour, goal_conditions


def step_skills(tree, b: int = 0) -> list:
    """Top-level steps as skill ids; a chain is (condition, [its steps])."""

    def describe(node):
        if node.role and node.role.value == "chain":
            from btuf.guided import chain_steps

            return (node.children[0].skill, [describe(s) for s in chain_steps(node)])
        return node.skill

    from btuf.guided import steps_node

    return [describe(s) for s in steps_node(behaviour(tree, b)).children]


def goals(tree, b: int = 0) -> list[str]:
    return [c.skill for c in goal_conditions(behaviour(tree, b))]


def step_paths(tree, b: int = 0) -> dict:
    return {".".join(map(str, e.path)): e.node.skill or e.node.children[0].skill for e in all_steps(behaviour(tree, b))}
