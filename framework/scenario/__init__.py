"""Scenario files: their reading, the set-up checks, the walking table."""
