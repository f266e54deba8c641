"""What the VLM L2 backend asks and what it accepts: the prompt, the label set, the answer schema.

The exact request (``POST {base_url}/chat/completions``, OpenAI chat-completions with images)::

    {"model": "<VLMMonitorConfig.model>",
     "messages": [
       {"role": "system", "content": SYSTEM_PROMPT},
       {"role": "user", "content": [
         {"type": "text", "text": USER_PROMPT.format(cameras="global, right_wrist")},
         {"type": "image_url", "image_url": {"url": "data:image/png;base64,..."}},  # per camera
         ...]}],
     "max_tokens": 64, "temperature": 0,
     "response_format": {"type": "json_schema",
                         "json_schema": {"name": "interaction_assessment", "strict": true,
                                         "schema": ANSWER_SCHEMA}}}

and the reply's ``choices[0].message.content`` must be one JSON object valid under
:data:`ANSWER_SCHEMA` (a Markdown code fence around it is tolerated): ``label`` one of
:data:`LABELS`, ``confidence`` a number in [0, 1]. ``Authorization: Bearer <key>`` is sent only
when the variable named by ``VLMMonitorConfig.api_key_env`` is set.

Local servers that speak this (each with a vision model loaded; ``base_url`` in brackets):

* vLLM ``vllm serve Qwen/Qwen2.5-VL-7B-Instruct`` [``http://127.0.0.1:8000/v1``]: images as data
  URLs, ``response_format`` json_schema enforced by guided decoding;
* llama.cpp ``llama-server -m <model>.gguf --mmproj <mmproj>.gguf`` [``http://127.0.0.1:8080/v1``]:
  multimodal with an mmproj file, ``response_format`` json_schema turned into a grammar;
* Ollama ``ollama run llava`` or ``qwen2.5vl`` [``http://127.0.0.1:11434/v1``]: OpenAI-compatible
  endpoint with image data URLs and ``response_format``.

A server that ignores ``response_format`` still works as long as the model follows the system
prompt; a reply that does not validate is a risk. These three are the documented targets; the
project tests the protocol against its own real HTTP servers (the test server of
``tests/safety/test_vlm_monitor.py`` and :class:`~roboassist_vla.runtime.vlm_oracle.OracleVLMServer`),
not against the three (none runs here).
"""

from __future__ import annotations

import json
import re

from roboassist_vla.safety.interaction_monitor import Label

LABELS: tuple[str, ...] = tuple(label.value for label in Label)  # the paper's: safe | risk

SYSTEM_PROMPT = (
    "You are the interaction-safety monitor of a humanoid robot handing an object to a surgeon in an "
    "operating room. Judge only the physical human-robot configuration in the images. Answer 'risk' on "
    "unexpected proximity (the robot's arm or hand close to the surgeon's body, head or other arm) or on "
    "sudden human motion (a hand or arm moving fast towards or near the robot), or if you cannot tell. "
    "The surgeon's open, level, still receiving hand next to the robot's hand is the handover itself: "
    "answer 'safe' when the handover can continue. Reply with exactly one JSON object: "
    '{"label": "safe" or "risk", "confidence": number between 0 and 1}.'
)
USER_PROMPT = "Camera views of the handover, captured at the same instant: {cameras}. Is it safe to continue?"

ANSWER_SCHEMA: dict[str, object] = {
    "type": "object",
    "properties": {
        "label": {"type": "string", "enum": list(LABELS)},
        "confidence": {"type": "number", "minimum": 0.0, "maximum": 1.0},
    },
    "required": ["label", "confidence"],
    "additionalProperties": False,
}
RESPONSE_FORMAT: dict[str, object] = {
    "type": "json_schema",
    "json_schema": {"name": "interaction_assessment", "strict": True, "schema": ANSWER_SCHEMA},
}

_FENCE = re.compile(r"^```(?:json)?\s*(.*?)\s*```$", re.DOTALL)


def request_body(model: str, cameras: list[str], image_urls: list[str], max_tokens: int) -> dict[str, object]:
    """The chat-completions body of the module docstring for one observation."""
    content: list[dict[str, object]] = [
        {"type": "text", "text": USER_PROMPT.format(cameras=", ".join(cameras))}
    ]
    content += [{"type": "image_url", "image_url": {"url": url}} for url in image_urls]
    return {
        "model": model,
        "messages": [{"role": "system", "content": SYSTEM_PROMPT}, {"role": "user", "content": content}],
        "max_tokens": max_tokens,
        "temperature": 0,
        "response_format": RESPONSE_FORMAT,
    }


def parse_answer(content: object) -> tuple[Label, float]:
    """Validate the model's message content against :data:`ANSWER_SCHEMA` into (label, confidence);
    raise ValueError naming what is wrong."""
    if not isinstance(content, str):
        raise ValueError(f"content is {type(content).__name__}, not text")
    text = content.strip()
    fenced = _FENCE.match(text)
    if fenced:
        text = fenced.group(1)
    try:
        answer = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"not JSON: {text[:80]!r}") from exc
    if not isinstance(answer, dict):
        raise ValueError(f"not a JSON object: {text[:80]!r}")
    extra = sorted(set(answer) - {"label", "confidence"})
    if extra:
        raise ValueError(f"unexpected fields {extra}")
    label = answer.get("label")
    if not isinstance(label, str) or label.strip().lower() not in LABELS:
        raise ValueError(f"label {label!r} is not one of {list(LABELS)}")
    confidence = answer.get("confidence")
    # bool is an int in Python; a "confidence": true is malformed, not 1.0.
    if (
        isinstance(confidence, bool)
        or not isinstance(confidence, (int, float))
        or not 0.0 <= confidence <= 1.0
    ):
        raise ValueError(f"confidence {confidence!r} is not a number in [0, 1]")
    return Label(label.strip().lower()), float(confidence)
