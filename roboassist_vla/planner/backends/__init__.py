"""Planner backends behind one interface (:class:`~roboassist_vla.planner.backends.base.PlannerBackend`).

``deterministic`` (default, offline, fast) and ``llm_openai`` (any OpenAI-compatible
chat-completions server); ``tokens`` counts what each planning call sends and receives; ``prompt``
serializes the context; ``error_model`` wraps a backend with simulated, seeded planning errors;
``config`` builds the backend named by ``--backend.type``.
"""
