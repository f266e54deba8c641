"""Demonstration data: LeRobot dataset features, the crash-safe recorder, per-episode metadata."""
