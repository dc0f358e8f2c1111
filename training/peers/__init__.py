"""Peers for `ascent bench`: the trainer's PyTorch model wrapped for inference (model.py), the same
repetition policy and statistics as src/bench/ (timing.py), and the comparison table (compare.py)."""
