"""Kept for tools/crawler_windows.py and tools/crawler_alternating.py only (delete with them):
the readers live in tools/gallop_tools/readers.py."""
from gallop_tools.readers import InputError, read_branch  # noqa: F401
