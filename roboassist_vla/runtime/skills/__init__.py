"""The deployment's skill library: one :class:`~roboassist_vla.runtime.skill.Skill` per planner skill
(``navigate``, ``retreat``, ``wait``, ``grasp_<object>``, ``place``, ``handover``), built by
:func:`~roboassist_vla.runtime.skills.library.build_skill`."""
