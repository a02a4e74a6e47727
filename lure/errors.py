"""Errors raised on bad input, always naming the file and what is wrong."""

from __future__ import annotations

from pathlib import Path


class DataError(ValueError):
    """A data file (or folder) could not be read as the format it claims to be."""

    def __init__(self, path: str | Path | None, message: str):
        self.path = None if path is None else Path(path)
        self.message = message
        super().__init__(f"{self.path}: {message}" if self.path is not None else message)
