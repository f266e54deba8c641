"""Evaluation: experiments, statistics (Wilson intervals), plots and reports."""
