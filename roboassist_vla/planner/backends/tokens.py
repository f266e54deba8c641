"""Token accounting with a real BPE tokenizer that works offline.

Uses ``bpe_openai`` (PyPI ``bpe-openai``), a tiktoken-compatible tokenizer whose wheels ship the
``o200k_base``/``cl100k_base`` vocabularies, so no vocabulary is downloaded at run time (tiktoken
itself fetches its vocabularies on first use and fails offline). Chat messages are counted the
way OpenAI documents for its chat models: each message costs its content and role tokens plus a
fixed framing overhead, and the reply is primed with 3 tokens.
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

    @property
    def total(self) -> int:
        return self.input_tokens + self.output_tokens

    def __add__(self, other: TokenUsage) -> TokenUsage:
        return TokenUsage(self.input_tokens + other.input_tokens, self.output_tokens + other.output_tokens)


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

    def count_messages(self, messages: Sequence[dict[str, str]]) -> int:
        total = REPLY_PRIMING_TOKENS
        for message in messages:
            total += MESSAGE_OVERHEAD_TOKENS + self.count(message["role"]) + self.count(message["content"])
        return total
