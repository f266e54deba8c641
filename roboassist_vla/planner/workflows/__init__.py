"""Workflow knowledge data files (``procedures.yaml``); a package so the YAML ships as package data."""
