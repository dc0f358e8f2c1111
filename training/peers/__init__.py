"""Peers for `ascent bench`: a compact PyTorch implementation of docs/MODEL.md (model.py), the same
repetition policy and statistics as src/bench/ (timing.py), and the comparison table (compare.py).
Standalone on purpose: it does not depend on the trainer package being written on branch `train`."""
