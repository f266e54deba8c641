"""LLM planner backend for any OpenAI-compatible chat-completions endpoint.

Works with vLLM, llama.cpp server, Ollama and hosted APIs: POST ``{base_url}/chat/completions``
with the serialized context as messages and a JSON schema generated from the skill library as
``response_format``. Every reply is parsed and checked (schema, preconditions, delivery order)
before it is returned; a malformed, unknown-skill, bad-parameter or invalid reply, an HTTP error
or a timeout costs one attempt, the validation error is fed back to the model, and after
``max_attempts`` the call raises :class:`BackendFailure`. An unvalidated LLM plan therefore never
reaches the executor. Token usage is read from the response's ``usage`` field, including the
prompt-cache hits in ``usage.prompt_tokens_details.cached_tokens`` where the server reports them
(counted with the offline tokenizer only when a server omits ``usage``).
"""

from __future__ import annotations

import json
import os
import socket
import urllib.error
import urllib.request
from dataclasses import dataclass

from roboassist_vla.planner.backends.base import PlanRequest, PlanResult
from roboassist_vla.planner.backends.prompt import build_messages, prompt_skills, rejection_message
from roboassist_vla.planner.backends.tokens import TokenCounter, TokenUsage
from roboassist_vla.planner.exceptions import BackendFailure, PlannerError
from roboassist_vla.planner.plan_validation import check_plan, parse_blocked, parse_plan


@dataclass(frozen=True)
class OpenAIChatConfig:
    """Endpoint settings (draccus-compatible: ``--planner.base_url=...`` etc.)."""

    base_url: str = "http://127.0.0.1:8000/v1"
    model: str = "default"
    #: Name of the environment variable that holds the API key (unset ⇒ no Authorization header).
    api_key_env: str = "OPENAI_API_KEY"
    timeout_s: float = 30.0
    max_attempts: int = 3
    temperature: float = 0.0
    max_tokens: int = 2048
    #: Send the plan schema as ``response_format`` (``json_schema``); some servers only know ``json_object``.
    structured_output: bool = True
    token_encoding: str = "o200k_base"

    def __post_init__(self) -> None:
        if not self.base_url.startswith(("http://", "https://")):
            raise ValueError(f"base_url {self.base_url!r} must start with http:// or https://")
        if self.max_attempts < 1:
            raise ValueError(f"max_attempts={self.max_attempts} must be ≥ 1")
        if self.timeout_s <= 0:
            raise ValueError(f"timeout_s={self.timeout_s} must be > 0")


class OpenAIChatBackend:
    name = "openai-chat"

    def __init__(self, config: OpenAIChatConfig) -> None:
        self.config = config
        self.counter = TokenCounter(config.token_encoding)

    def _post(self, messages: list[dict[str, str]], schema: dict[str, object]) -> dict[str, object]:
        body: dict[str, object] = {
            "model": self.config.model,
            "messages": messages,
            "temperature": self.config.temperature,
            "max_tokens": self.config.max_tokens,
        }
        if self.config.structured_output:
            body["response_format"] = {
                "type": "json_schema",
                "json_schema": {"name": "plan", "schema": schema},
            }
        else:
            body["response_format"] = {"type": "json_object"}
        headers = {"Content-Type": "application/json"}
        key = os.environ.get(self.config.api_key_env)
        if key:
            headers["Authorization"] = f"Bearer {key}"
        req = urllib.request.Request(
            self.config.base_url.rstrip("/") + "/chat/completions",
            data=json.dumps(body).encode(),
            headers=headers,
            method="POST",
        )
        with urllib.request.urlopen(req, timeout=self.config.timeout_s) as resp:
            return json.loads(resp.read().decode())

    def _reply(self, messages: list[dict[str, str]], schema: dict[str, object]) -> tuple[str, TokenUsage]:
        data = self._post(messages, schema)
        try:
            content = data["choices"][0]["message"]["content"]  # type: ignore[index]
        except (KeyError, IndexError, TypeError):
            raise PlannerError(f"response has no choices[0].message.content: {str(data)[:200]}") from None
        if not isinstance(content, str):
            raise PlannerError("choices[0].message.content is not a string")
        usage = data.get("usage")
        if isinstance(usage, dict) and "prompt_tokens" in usage and "completion_tokens" in usage:
            prompt = int(usage["prompt_tokens"])
            details = usage.get("prompt_tokens_details")
            cached = details.get("cached_tokens") if isinstance(details, dict) else None
            cached = min(max(int(cached), 0), prompt) if isinstance(cached, int | float) else 0
            return content, TokenUsage(prompt, int(usage["completion_tokens"]), cached)
        return content, TokenUsage(self.counter.count_messages(messages), self.counter.count(content))

    def plan(self, request: PlanRequest) -> PlanResult:
        messages = build_messages(request)
        schema = prompt_skills(request).json_schema()
        usage = TokenUsage()
        errors: list[str] = []
        for attempt in range(1, self.config.max_attempts + 1):
            try:
                content, used = self._reply(messages, schema)
            except urllib.error.HTTPError as err:
                errors.append(f"HTTP {err.code}")
                continue
            except TimeoutError:
                errors.append(f"timeout after {self.config.timeout_s} s")
                continue
            except urllib.error.URLError as err:
                reason = (
                    "timeout" if isinstance(err.reason, TimeoutError | socket.timeout) else str(err.reason)
                )
                errors.append(f"connection error: {reason}")
                continue
            except (PlannerError, json.JSONDecodeError) as err:
                errors.append(f"bad response: {err}")
                continue
            usage = usage + used
            try:
                tasks = parse_plan(content, request.skills)
                blocked = parse_blocked(content)
                check_plan(tasks, request, blocked)
            except PlannerError as err:
                errors.append(str(err))
                messages = [*messages, {"role": "assistant", "content": content}, rejection_message(err)]
                continue
            return PlanResult(tasks, usage=usage, blocked=blocked, attempts=attempt)
        raise BackendFailure(
            self.name, self.config.max_attempts, errors, usage.input_tokens, usage.output_tokens
        )

    def account(self, request: PlanRequest, result: PlanResult) -> TokenUsage:
        return result.usage if result.usage is not None else TokenUsage()
