"""Hypothesis strategies: random workflows (procedures) over the paper's object set."""

from __future__ import annotations

from hypothesis import strategies as st

from roboassist_vla.planner.human_track import Channel
from roboassist_vla.planner.vocabulary import HANDOVER_SLOTS, OBJECTS
from roboassist_vla.planner.workflow_knowledge import (
    DeliveryMode,
    NeedSpec,
    NodeSpec,
    Procedure,
    StageSpec,
    WorkflowKnowledge,
)


@st.composite
def procedures(draw: st.DrawFn) -> Procedure:
    objects = draw(st.permutations(OBJECTS))
    n_stages = draw(st.integers(1, 4))
    stages, nodes, used, places = [], [], 0, 0
    for k in range(n_stages):
        node_id = f"event_{k}"
        nodes.append(node_id)
        channels = draw(
            st.sampled_from([frozenset(Channel), frozenset({Channel.VOICE}), frozenset({Channel.VISUAL})])
        )
        node = NodeSpec(
            node_id,
            f"s{k}",
            f"step {k} finished",
            (),
            channels,
            (f"step {k} is done",),
            (f"step {k} is not done",),
            node_id,
        )
        needs = []
        for _ in range(draw(st.integers(1, 3))):
            if used == len(objects):
                break
            obj = objects[used]
            used += 1
            mode = draw(st.sampled_from(list(DeliveryMode)))
            if mode is DeliveryMode.PLACE:
                if places == len(HANDOVER_SLOTS):
                    mode = DeliveryMode.HANDOVER
                places += mode is DeliveryMode.PLACE
            gates = draw(st.sampled_from([(), (node_id,), tuple(nodes[-2:])]))
            needs.append(NeedSpec(f"s{k}.{obj}", f"s{k}", k, obj, mode, gates))
        lo = draw(st.floats(5.0, 20.0))
        stages.append(
            StageSpec(f"s{k}", f"stage {k}", (lo, lo + draw(st.floats(0.0, 15.0))), node, tuple(needs))
        )
    return Procedure("random", "random procedure", tuple(stages))


def workflow_of(procedure: Procedure) -> WorkflowKnowledge:
    return WorkflowKnowledge((procedure,))
