"""The window protocol on a hand-made folder, counted by hand."""

import numpy as np

from ascent_train.data import WindowSpec, load_windows, read_scene

# hist 3 × 1 frame, future 2 × 2 frames: span (3−1)·1 + 2·2 + 1 = 7 frames.
SPEC = WindowSpec(hist_len=3, hist_step=1, fut_len=2, fut_step=2)


def write(path, rows, header=False):
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = ["Frame ID x y z Headwind Crosswind"] if header else []
    lines.append("# a comment")
    lines += [f"{f} {i} {f}.0 {k} 0.5 1 2" for f, i, k in rows]
    path.write_text("\n".join(lines) + "\n")


def folder(tmp_path):
    # a.txt, frames 0..9: start frames 0..3.
    #   A at every frame: 4 windows. B from frame 2: starts 2, 3. C misses frame 5: none.
    rows = [(f, "A", 1) for f in range(10)] + [(f, "B", 2) for f in range(2, 10)]
    rows += [(f, "C", 3) for f in range(10) if f != 5]
    write(tmp_path / "a.txt", sorted(rows))
    # sub/b.txt, frames 100..107: starts 100, 101 for ids "9" and "10" ("10" sorts first).
    rows = [(f, i, 4) for f in range(100, 108) for i in ("9", "10")]
    write(tmp_path / "sub" / "b.txt", rows, header=True)
    (tmp_path / "notes.md").write_text("not a scene file\n")
    return tmp_path


def test_span_of_the_default_config():
    assert WindowSpec().span == 131


def test_counts_and_order(tmp_path):
    w = load_windows(folder(tmp_path), SPEC, cache=False)
    assert len(w) == 4 + 2 + 2 * 2
    assert w.n_windows() == 4 + 2
    got = [(w.files[f].split("/")[-1], int(s), i) for f, s, i in zip(w.file_index, w.start, w.ids)]
    assert got == [("a.txt", 0, "A"), ("a.txt", 1, "A"), ("a.txt", 2, "A"), ("a.txt", 2, "B"),
                   ("a.txt", 3, "A"), ("a.txt", 3, "B"),
                   ("b.txt", 100, "10"), ("b.txt", 100, "9"), ("b.txt", 101, "10"), ("b.txt", 101, "9")]
    # A at s = 1: history frames 1, 2, 3; future frames 3 + 2 = 5 and 7 (x holds the frame number).
    np.testing.assert_array_equal(w.hist[1, :, 0], [1, 2, 3])
    np.testing.assert_array_equal(w.fut[1, :, 0], [5, 7])
    np.testing.assert_array_equal(w.hist[3, :, 1], [2, 2, 2])


def test_stride_counts_from_each_files_first_frame(tmp_path):
    w = load_windows(folder(tmp_path), WindowSpec(3, 1, 2, 2, stride=2), cache=False)
    # a.txt starts 0, 2 → A, A, B; b.txt start 100 → "10", "9".
    assert [(int(s), i) for s, i in zip(w.start, w.ids)] == [(0, "A"), (2, "A"), (2, "B"), (100, "10"), (100, "9")]


def test_cache_gives_the_same_windows(tmp_path):
    d = folder(tmp_path)
    a = load_windows(d, SPEC)
    b = load_windows(d, SPEC)
    assert list((d / ".ascent-cache").glob("*.npz"))
    np.testing.assert_array_equal(a.hist, b.hist)
    assert a.ids == b.ids and a.files == b.files


def test_reader_rejects_duplicates(tmp_path):
    write(tmp_path / "d.txt", [(1, "A", 0), (1, "A", 1)])
    try:
        read_scene(tmp_path / "d.txt")
    except ValueError as e:
        assert "twice" in str(e)
    else:
        raise AssertionError("duplicate sample accepted")


def test_counts_match_the_rust_window_protocol(tmp_path):
    """Same samples and windows as `ascent eval` (src/data/windows.rs) on a simulated folder."""
    import json
    import os
    import subprocess

    import pytest

    binary = os.environ.get("ASCENT_BIN")
    if not binary:
        pytest.skip("ASCENT_BIN is not set: set it to target/release/ascent to compare window counts with Rust")
    subprocess.run([binary, "simulate", "--out", str(tmp_path), "--hours", "3", "--test-hours", "0", "--seed", "4"],
                   check=True, capture_output=True)
    for stride in (1, 3):
        r = subprocess.run([binary, "eval", "--baseline", "cv", "--json", "--hist-len", "11", "--hist-step", "1",
                            "--fut-len", "12", "--fut-step", "10", "--stride", str(stride), str(tmp_path / "train")],
                           check=True, capture_output=True, text=True)
        rust = json.loads(r.stdout)
        w = load_windows(tmp_path / "train", WindowSpec(stride=stride), cache=False)
        assert (len(w), w.n_windows()) == (rust["aircraft"], rust["windows"])
        assert len(w) > 0
