"""Choosing a planner backend from flags: ``--backend.type=deterministic|llm --backend.base_url=...``."""

from __future__ import annotations

from dataclasses import dataclass

from roboassist_vla.planner.backends.base import PlannerBackend
from roboassist_vla.planner.backends.deterministic import DeterministicBackend, DeterministicConfig
from roboassist_vla.planner.backends.error_model import ErrorInjectingBackend, PlannerErrorModel
from roboassist_vla.planner.backends.llm_openai import OpenAIChatBackend, OpenAIChatConfig

BACKEND_TYPES = ("deterministic", "llm")


@dataclass(frozen=True)
class BackendConfig:
    """Which planner backend every method uses; the ``llm`` fields mirror :class:`OpenAIChatConfig`."""

    #: ``deterministic`` (offline, default) or ``llm`` (an OpenAI-compatible chat-completions server).
    type: str = "deterministic"
    base_url: str = OpenAIChatConfig.base_url
    model: str = OpenAIChatConfig.model
    #: Environment variable holding the API key (unset ⇒ no Authorization header).
    api_key_env: str = OpenAIChatConfig.api_key_env
    timeout_s: float = OpenAIChatConfig.timeout_s
    max_attempts: int = OpenAIChatConfig.max_attempts
    structured_output: bool = OpenAIChatConfig.structured_output
    token_encoding: str = OpenAIChatConfig.token_encoding

    def __post_init__(self) -> None:
        if self.type not in BACKEND_TYPES:
            raise ValueError(f"backend.type={self.type!r} must be one of {list(BACKEND_TYPES)}")
        if self.type == "llm":
            self.llm_config()  # validates base_url, timeout_s, max_attempts

    def llm_config(self) -> OpenAIChatConfig:
        return OpenAIChatConfig(
            base_url=self.base_url,
            model=self.model,
            api_key_env=self.api_key_env,
            timeout_s=self.timeout_s,
            max_attempts=self.max_attempts,
            structured_output=self.structured_output,
            token_encoding=self.token_encoding,
        )


def make_backend(config: BackendConfig, errors: PlannerErrorModel | None = None) -> PlannerBackend:
    """The configured backend, wrapped in the simulated error model when it is on.

    The error model simulates LLM mistakes for the deterministic backend; a real LLM makes its own,
    so combining them is refused.
    """
    errors = errors or PlannerErrorModel()
    if config.type == "llm":
        if errors.enabled:
            raise ValueError(
                "planner_error.p_task must be 0 with backend.type=llm (a real LLM makes its own errors)"
            )
        return OpenAIChatBackend(config.llm_config())
    backend = DeterministicBackend(DeterministicConfig(config.token_encoding))
    return ErrorInjectingBackend(backend, errors, config.token_encoding) if errors.enabled else backend
