"""Baselines with the same skills, memory and safety interface as RoboAssist.

``scripted_fsm`` (fixed states and transitions), ``reactive_agent`` (flat context, regenerates the
remaining plan after relevant changes) and ``full_replan`` (RoboAssist's representation, gates,
memory and history, but regenerates every pending task whenever it replans).
"""
