"""The planner-string vocabulary shared by the dispatcher (:mod:`vkc_up.planners.dispatch`) and the
width-search planners (:mod:`vkc_up.planners.width_search`), so that each name has one definition."""

#: The LAPKT width-search variants: a planner string whose head (before ``:``) is one of these goes to
#: :mod:`vkc_up.planners.width_search`.
WIDTH_SEARCH_VARIANTS = ("iws", "siw", "bfws")

#: The planner used when none is named. Staged BFWS (in this process, then on LAPKT), chosen by the planner comparison in
#: ``benchmarks/planner_comparison.py``: it solves every rearrangement task of both encodings there,
#: while SIW is incomplete on the conventional encoding and the paper's IW(1), IW(2), BrFS recipe does
#: not scale to many objects.
DEFAULT_PLANNER = "bfws"
