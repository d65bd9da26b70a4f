"""The PDDL file names every export writes, and a UP problem's PDDL text as unified-planning's own
``PDDLWriter`` writes it (``vkc-up export`` writes our :func:`~vkc_up.domains.lifted_pddl.to_pddl`
text instead)."""

from __future__ import annotations

DOMAIN_FILE = "domain.pddl"
PROBLEM_FILE = "problem.pddl"


def pddl_texts(problem) -> tuple[str, str]:
    """``(domain, problem)`` PDDL text of a UP problem, from UP's ``PDDLWriter``."""
    from unified_planning.io import PDDLWriter

    writer = PDDLWriter(problem)
    return writer.get_domain(), writer.get_problem()
