"""Thin entry: ``python deploy/run.py [--flag=value ...]`` is ``roboassist deploy``."""

import sys

from roboassist_vla.cli import main

if __name__ == "__main__":
    sys.exit(main(["deploy", *sys.argv[1:]]))
