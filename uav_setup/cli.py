"""The command lines of the project's scripts: a bad one stops with one line and exit code 2, before
anything starts (argparse's usage block is for ``--help``)."""
from __future__ import annotations

import argparse
import sys
from typing import NoReturn

from uav_model.airframe import VehicleParams, load_params
from uav_model.parameters import setting


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose every error is one line and exit code 2."""

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(2)

    def settings(self, cls, option: str, texts: list[str], reserved: dict[str, str]) -> dict[str, object]:
        """The fields of config class ``cls`` that ``option``'s ``NAME=VALUE`` texts set, each checked against
        its spec; a field of ``reserved`` (name: the option that sets it instead) is refused."""
        fields = {}
        for text in texts:
            try:
                name, value = setting(cls, text)
            except ValueError as e:
                self.error(f"{option}: {e}")
            if name in reserved:
                self.error(f"{option} {text}: {name} is the script's own ({reserved[name]})")
            fields[name] = value
        return fields

    def vehicle_params(self, option: str, path) -> VehicleParams:
        """The vehicle parameter file ``path`` that ``option`` names, read (uav_model.airframe.load_params);
        one that cannot be read is the error."""
        try:
            return load_params(path)
        except (OSError, ValueError, KeyError) as e:
            self.error(f"{option} {path}: {e}")
