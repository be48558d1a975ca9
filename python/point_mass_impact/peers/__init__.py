"""Peers: other codes run on the same impacts, to compare with the FMU (not part of CI)."""
