"""Perception models trained by the project (torch); nothing here is imported by the safety core."""
