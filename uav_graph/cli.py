"""The command lines of the project's scripts: a bad one stops with one line and exit code 2, before
anything starts (argparse's usage block is for ``--help``)."""
from __future__ import annotations

import argparse
import sys


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose every error is one line and exit code 2."""

    def error(self, message: str):
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(2)
