"""How the Table 1 evaluation scores a plan (needs WordNet for the end-to-end case)."""

from mlnplan.plans.evaluation import scored_binding
from mlnplan.plans.plan_types import PLANNED, Binding, Plan, PlanStep


def test_a_refined_step_is_scored_on_its_sub_steps_grounded_binding():
    # "Serve some wine." is refined; its abstract binding comes first in the plan
    p = Plan("Make an Italian dinner.", PLANNED, steps=(
        PlanStep("Serve some wine.", "Serving", (Binding("theme", "wine.n.01", abstract=True),)),
        PlanStep("Fill the glass with the beverage.", "Filling",
                 (Binding("stuff", "wine.n.01", object="target", object_type="vintage.n.01",
                          probability=0.99),), depth=1)))
    assert scored_binding(p, "wine.n.01").object == "target"
    assert scored_binding(p, "glass.n.02") is None


def test_context_case_with_a_refined_step_end_to_end(wordnet):
    from mlnplan.plans import load_kb, plan
    from mlnplan.plans.evidence import needed_concepts
    from mlnplan.plans.world import parse_world

    kb = load_kb()
    sheet = next(s for s in kb.sheets if s.title == "Make an Italian dinner.")
    objs = [{"id": f"o{i}", "type": c} for i, (c, _) in enumerate(needed_concepts(sheet))
            if c != "wine.n.01"] + [{"id": "target", "type": "vintage.n.01"}]
    p = plan(sheet.title, parse_world({"objects": objs}), kb=kb)
    first = next(b for s in p.steps for b in s.bindings if b.concept == "wine.n.01")
    assert first.abstract and first.object is None        # what the old scoring read
    assert scored_binding(p, "wine.n.01").object == "target"
