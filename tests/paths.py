"""Where the project's folders are, for tests in any subfolder of ``tests/``."""

from pathlib import Path

PROJECT = Path(__file__).resolve().parents[1]
SHARED = PROJECT.parent / "shared"  # public data beside the project (``../shared``), if present
