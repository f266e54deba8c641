"""LeRobot feature specifications of our datasets (``observation.state``, ``action``, cameras)."""

from __future__ import annotations

from collections.abc import Sequence

from roboassist_vla.data.exceptions import InvalidFeatureError

Features = dict[str, dict]
MIN_VIDEO_SIDE = 32


def image_key(camera: str) -> str:
    """LeRobot's key for a camera stream."""
    return f"observation.images.{camera}"


def dataset_features(
    state_names: Sequence[str],
    action_names: Sequence[str],
    cameras: Sequence[str],
    height: int,
    width: int,
    use_videos: bool = True,
) -> Features:
    """Features of one skill dataset: float32 state and action vectors named per element, and one
    RGB stream per camera (video-encoded by default, as LeRobot v3 datasets are).

    Raises:
        InvalidFeatureError: a video stream narrower than 32 px; SVT-AV1, LeRobot's encoder, kills
            the process with SIGFPE below that (seen here with 16 and 24 px wide frames).
    """
    if use_videos and cameras and (width < MIN_VIDEO_SIDE or height < MIN_VIDEO_SIDE):
        raise InvalidFeatureError(
            image_key(cameras[0]),
            (height, width, 3),
            f"video frames of at least {MIN_VIDEO_SIDE}x{MIN_VIDEO_SIDE} px",
        )
    features: Features = {
        "observation.state": {"dtype": "float32", "shape": (len(state_names),), "names": list(state_names)},
        "action": {"dtype": "float32", "shape": (len(action_names),), "names": list(action_names)},
    }
    for camera in cameras:
        features[image_key(camera)] = {
            "dtype": "video" if use_videos else "image",
            "shape": (height, width, 3),
            "names": ["height", "width", "channels"],
        }
    return features


def feature_mismatch(expected: Features, found: Features) -> str | None:
    """The first user feature that differs between two specs (dtype, shape or names), or None.

    LeRobot adds bookkeeping features (``timestamp``, ``frame_index``, ...) to every dataset; only
    the features we declare are compared, plus any declared feature missing from ``found``.
    """
    for key, spec in expected.items():
        other = found.get(key)
        if other is None:
            return f"{key} (missing from the existing dataset)"
        for field in ("dtype", "shape", "names"):
            a, b = spec.get(field), other.get(field)
            if field == "shape":
                a, b = tuple(a), tuple(b)
            if a != b:
                return f"{key}.{field} (existing {b!r}, new {a!r})"
    extra = sorted(set(found) - set(expected) - _LEROBOT_BOOKKEEPING)
    return f"{extra[0]} (only in the existing dataset)" if extra else None


_LEROBOT_BOOKKEEPING = {"timestamp", "frame_index", "episode_index", "index", "task_index"}
