"""Token accounting with a real BPE tokenizer that works offline.

Uses ``bpe_openai`` (PyPI ``bpe-openai``), a tiktoken-compatible tokenizer whose wheels ship the
``o200k_base``/``cl100k_base`` vocabularies, so no vocabulary is downloaded at run time (tiktoken
itself fetches its vocabularies on first use and fails offline). Chat messages are counted the
way OpenAI documents for its chat models: each message costs its content and role tokens plus a
fixed framing overhead, and the reply is primed with 3 tokens.

Prompt caching: the system message (instructions and the skill library K, identical for every
call of a session and for every method) is a static prefix that a prefix-caching server (vLLM's
automatic prefix caching, SGLang, llama.cpp ``cache_prompt``, hosted APIs above their minimum
prompt length) serves from its cache once warm. ``TokenUsage.cached_input_tokens`` is the part
of ``input_tokens`` served that way (the server's ``usage.prompt_tokens_details.cached_tokens``,
or, for deterministic runs, the static prefix of every call after the session's first). It is a
*subset* of the input tokens: the paper's post-update token count keeps counting every token
sent; the uncached count is reported beside it, never instead of it.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from typing import Any

MESSAGE_OVERHEAD_TOKENS = 3
REPLY_PRIMING_TOKENS = 3
DEFAULT_ENCODING = "o200k_base"


@dataclass(frozen=True, slots=True)
class TokenUsage:
    input_tokens: int = 0
    output_tokens: int = 0
    #: Part of ``input_tokens`` served from the server's prompt (prefix) cache.
    cached_input_tokens: int = 0

    def __post_init__(self) -> None:
        if not 0 <= self.cached_input_tokens <= self.input_tokens:
            raise ValueError(
                f"cached_input_tokens={self.cached_input_tokens} must be within "
                f"[0, input_tokens={self.input_tokens}]"
            )

    @property
    def total(self) -> int:
        return self.input_tokens + self.output_tokens

    @property
    def uncached_total(self) -> int:
        """Input tokens the server had to prefill plus output tokens."""
        return self.total - self.cached_input_tokens

    def __add__(self, other: TokenUsage) -> TokenUsage:
        return TokenUsage(
            self.input_tokens + other.input_tokens,
            self.output_tokens + other.output_tokens,
            self.cached_input_tokens + other.cached_input_tokens,
        )


@cache
def _encoding(name: str) -> Any:
    with warnings.catch_warnings():
        # bpe-openai 0.1.4 reads its bundled vocabularies with importlib.resources.open_binary.
        warnings.simplefilter("ignore", DeprecationWarning)
        import bpe_openai

        return bpe_openai.get_encoding(name)


@dataclass(frozen=True, slots=True)
class TokenCounter:
    """Counts tokens of text and chat messages with a shipped BPE vocabulary."""

    encoding: str = DEFAULT_ENCODING

    def count(self, text: str) -> int:
        return len(_encoding(self.encoding).encode(text))

    def count_message(self, message: dict[str, str]) -> int:
        """One message with its framing (what it adds to a chat prompt)."""
        return MESSAGE_OVERHEAD_TOKENS + self.count(message["role"]) + self.count(message["content"])

    def count_messages(self, messages: Sequence[dict[str, str]]) -> int:
        return REPLY_PRIMING_TOKENS + sum(self.count_message(m) for m in messages)
