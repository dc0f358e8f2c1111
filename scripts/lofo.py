#!/usr/bin/env python3
"""Leave-one-field-out evaluation on real recordings: each field scored by a model whose fine-tuning
never saw that field (docs/EVAL.md, "Fields the model never saw").

    python3 scripts/lofo.py REAL PRETRAINED OUT [--folds 4] [--epochs 6] [--stride 4] ...

REAL is a folder as `scripts/ils-scenes.py` writes it: `scenes/NAME.json` (the field's frame;
its `name` is the airport's code) and `train/NAME.txt` (the recording on that frame). Samples of
one airport are one field. PRETRAINED is the weights to fine-tune from (trained on SIMULATED
traffic only, so it holds no real field).

The fields are dealt into `--folds` groups in the order of their codes (A, B, C, D, A, ...): the
assignment looks at nothing but the names. For each group G:

1. every recording of the other fields is cut in time: its first 75 % of frames trains, its last
   25 % (after a gap of one window, history and future, so no two windows on either side share a
   second or nearly do) validates: the validation chooses the epoch (early stopping) and the
   temperature of the mode probabilities, and never comes from G;
   with `--val-fields`, validation is instead the whole recordings of the next group's fields
   (G + 1, modulo the number of groups) and the remaining groups train, all of their time: the
   epoch and the temperature are then chosen on fields the model never trained on, as G's are
   (nested: a time split of the training fields chose for those fields, not for unseen ones,
   docs/EVAL.md);
2. `python -m ascent_train --init PRETRAINED` fine-tunes on that (OUT/fold-G/);
3. `ascent eval` scores each field of G, all of its windows, with that model, with PRETRAINED,
   with the embedded KBTP-only model of its shape, and with constant velocity (`--baseline cv`), plus the fine-tuned
   model's NLL and ECE (`--calibration`).

Nothing in G chose anything. OUT/report.md gets the table per field, the median over fields, the
error per horizon and the calibration, pooled over all windows; OUT/report.json the numbers.
Fine-tuning runs one after another (each uses `--threads`).
A fold whose model exists is not fine-tuned again, and each field's scores are kept in
OUT/fold-G/score/CODE.json under what made them (the models, the binary, the options): a run without
`--only-fold` after the folds ran one by one assembles the whole report without scoring again.
`--top-k N` adds each fine-tuned model's N most probable modes (a K = 20 model beside K = 5 ones).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The most fields and folds this script takes (a user's folder could hold anything).
MAX_FIELDS = 256
MAX_FOLDS = 64
#: The most rows one recording may have (ils-scenes' recordings have about 50,000).
MAX_ROWS = 5_000_000
TRAIN_FRACTION = 0.75


def read_rows(path: Path) -> list[tuple[int, str]]:
    """The scene file's lines with their frame numbers (frame, id, x, y, z, wind x, wind y)."""
    rows = []
    with path.open() as f:
        for n, line in enumerate(f, 1):
            if n > MAX_ROWS:
                raise SystemExit(f"error: {path}: more than {MAX_ROWS} rows")
            parts = line.split()
            if not parts:
                continue
            try:
                rows.append((int(parts[0]), line if line.endswith("\n") else line + "\n"))
            except ValueError:
                raise SystemExit(f"error: {path}:{n}: the first column is not a frame number: {line.strip()!r}")
    if not rows:
        raise SystemExit(f"error: {path}: no rows")
    return rows


def write_whole(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".part")
    tmp.write_text(text)
    os.replace(tmp, path)


#: The embedded models trained on SIMULATED KBTP traffic only, by window shape (hist_len,
#: hist_dt_s, fut_len, fut_dt_s): the "KBTP-only" column scores the one of the fine-tuned model's
#: shape (`h11-k5` and `h16-k5` themselves are generalists, this script's final models).
SHIPPED = {(11, 1, 12, 10): "kbtp-h11-k5", (4, 5, 24, 5): "kbtp-h16-k5", (40, 1, 12, 10): "kbtp-h40-k20"}


def weights_config(weights: Path) -> dict:
    """The weights' config (the safetensors header's `ascent.config` metadata)."""
    with weights.open("rb") as f:
        n = int.from_bytes(f.read(8), "little")
        if not 0 < n <= 100 << 20:
            raise SystemExit(f"error: {weights}: not a safetensors file (header of {n} bytes)")
        header = json.loads(f.read(n))
    cfg = json.loads(header.get("__metadata__", {}).get("ascent.config", "null") or "null")
    if not cfg:
        raise SystemExit(f"error: {weights}: no ascent.config in its metadata")
    return cfg


def window_frames(cfg: dict) -> int:
    """History span plus future span, in frames (1 s each), of a config's window."""
    return int(round((cfg["hist_len"] - 1) * cfg["hist_dt_s"] + cfg["fut_len"] * cfg["fut_dt_s"])) + 1


def shape(cfg: dict) -> tuple[int, int, int, int]:
    return (cfg["hist_len"], round(cfg["hist_dt_s"]), cfg["fut_len"], round(cfg["fut_dt_s"]))


def cv_args(cfg: dict) -> list[str]:
    """`ascent eval --baseline cv` on the windows of a config's shape (the model's own windows)."""
    hl, hs, fl, fs = shape(cfg)
    return ["--baseline", "cv", "--hist-len", str(hl), "--hist-step", str(hs), "--fut-len", str(fl),
            "--fut-step", str(fs)]


def stamp(path: Path) -> list:
    """What identifies a file's version for the score cache: its path, size and modification time."""
    st = Path(path).stat()
    return [str(Path(path).resolve()), st.st_size, st.st_mtime_ns]


def cached(path: Path, key: dict, compute):
    """`compute()`, or what an earlier run wrote to `path` under the same `key` (the models, the
    binary and the options that made it): assembling the report of every fold again costs no
    `ascent eval` of a fold already scored."""
    if path.is_file():
        try:
            old = json.loads(path.read_text())
            if old.get("key") == key:
                return old["value"]
        except (ValueError, KeyError):
            pass
    value = compute()
    write_whole(path, json.dumps({"key": key, "value": value}))
    return value


def trained_for(model: Path) -> int | None:
    """The seconds the trainer says it took (its log beside the model), for a fold trained by an
    earlier run: the report's times stay those of the fine-tuning, not of this run."""
    log = model.with_suffix(".log.jsonl")
    try:
        for line in log.read_text().splitlines():
            e = json.loads(line)
            if e.get("event") == "done" and isinstance(e.get("time_s"), (int, float)):
                return round(e["time_s"])
    except (OSError, ValueError):
        return None
    return None


def eval_json(ascent: str, target: Path, *args: str) -> dict:
    cmd = [ascent, "eval", "--json", "--backend", "cpu", *args, str(target)]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"error: {' '.join(cmd)} failed:\n{out.stderr}")
    return json.loads(out.stdout)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("real", type=Path, help="scripts/ils-scenes.py output (scenes/, train/)")
    ap.add_argument("pretrained", type=Path, help="weights to fine-tune from (SIMULATED pretraining)")
    ap.add_argument("out", type=Path)
    ap.add_argument("--folds", type=int, default=4)
    ap.add_argument("--epochs", type=int, default=6)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--beta", type=float, default=1.0, help="the trainer's --beta (smooth-L1's, km)")
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--stride", type=int, default=4, help="training and validation stride")
    ap.add_argument("--patience", type=int, default=2)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--ascent", default=str(ROOT / "target" / "release" / "ascent"))
    ap.add_argument("--python", default=str(ROOT / "training" / ".venv" / "bin" / "python"))
    ap.add_argument("--only-fold", type=int, default=None, help="run one fold (the report covers the folds done)")
    ap.add_argument("--final", action="store_true",
                    help="also fine-tune on every field (OUT/fold-all/model.safetensors, the model to ship: "
                         "the folds measure its recipe on fields it never saw)")
    ap.add_argument("--no-folds", action="store_true", help="with --final: only the final model")
    ap.add_argument("--val-fields", action="store_true",
                    help="validate each fold on the whole recordings of the next fold's fields instead of the "
                         "end of every training recording (the final model keeps the time split)")
    ap.add_argument("--extra-data", action="append", default=[], type=Path, metavar="DIR",
                    help="SIMULATED data mixed into every fold's fine-tuning (training only, never validation), "
                         "so the model keeps what pretraining taught it: fine-tuned on calibration flights "
                         "alone it forgets pattern traffic (docs/EVAL.md). Repeatable")
    ap.add_argument("--extra-stride", type=int, default=16, help="stride of --extra-data")
    ap.add_argument("--top-k", type=int, default=None, metavar="N",
                    help="also score each fine-tuned model on its N most probable modes (`ascent eval --top-k`): "
                         "minFDE_N of a K-mode model, comparable with an N-mode model's (h40-k20's 5 beside K = 5)")
    ap.add_argument("--sim-test", type=Path, default=None, metavar="DIR",
                    help="a SIMULATED test set (KBTP's, say) each fold's model is also scored on, against "
                         "constant velocity: what fine-tuning on real flights costs on pattern traffic")
    a = ap.parse_args(argv)
    if not 2 <= a.folds <= MAX_FOLDS:
        raise SystemExit(f"error: --folds must be 2 to {MAX_FOLDS}")
    if not a.pretrained.is_file():
        raise SystemExit(f"error: {a.pretrained}: no such weights file")

    # Fields: airport code -> its recordings.
    fields: dict[str, list[str]] = {}
    scenes = sorted((a.real / "scenes").glob("*.json"))
    if not scenes or len(scenes) > MAX_FIELDS:
        raise SystemExit(f"error: {a.real}/scenes holds {len(scenes)} scene files (1 to {MAX_FIELDS})")
    for s in scenes:
        name = json.loads(s.read_text()).get("name") or s.stem
        if not (a.real / "train" / f"{s.stem}.txt").is_file():
            raise SystemExit(f"error: {s} has no recording {a.real}/train/{s.stem}.txt")
        fields.setdefault(str(name), []).append(s.stem)
    codes = sorted(fields)
    if len(codes) < a.folds:
        raise SystemExit(f"error: {len(codes)} fields cannot fill {a.folds} folds")
    fold_of = {c: i % a.folds for i, c in enumerate(codes)}
    cfg = weights_config(a.pretrained)
    if a.top_k is not None and not 1 <= a.top_k < cfg["modes"]:
        raise SystemExit(f"error: --top-k {a.top_k}: the model has {cfg['modes']} modes (1 to {cfg['modes'] - 1})")
    gap = window_frames(cfg)
    shipped = SHIPPED.get(shape(cfg))
    a.cfg = cfg
    a.out.mkdir(parents=True, exist_ok=True)
    rows: list[dict] = []
    timings = {}
    sim: dict[int, tuple[float, float, float]] = {}

    groups: list = [] if a.no_folds else [g for g in range(a.folds) if a.only_fold in (None, g)]
    if a.final:
        groups.append("all")  # no field held out
    for g in groups:
        fold = a.out / f"fold-{g}"
        (fold / "train").mkdir(parents=True, exist_ok=True)
        (fold / "val").mkdir(parents=True, exist_ok=True)
        counts = {"train rows": 0, "val rows": 0}
        # With --val-fields, the fields of the next group validate whole (never the final model's).
        val_group = (g + 1) % a.folds if a.val_fields and g != "all" else None
        validating = [c for c in codes if val_group is not None and fold_of[c] == val_group]
        for code in codes:
            if fold_of[code] == g:
                continue
            for stem in fields[code]:
                rec = read_rows(a.real / "train" / f"{stem}.txt")
                if val_group is not None:
                    whole = [line for _, line in rec]
                    train, val = ([], whole) if fold_of[code] == val_group else (whole, [])
                else:
                    lo, hi = min(r[0] for r in rec), max(r[0] for r in rec)
                    cut = lo + int(TRAIN_FRACTION * (hi - lo))
                    train = [line for fr, line in rec if fr < cut]
                    val = [line for fr, line in rec if fr >= cut + gap]
                counts["train rows"] += len(train)
                counts["val rows"] += len(val)
                for part, lines in (("train", train), ("val", val)):
                    # A field that only validates (or only trains) leaves no empty file on the other side.
                    if lines:
                        write_whole(fold / part / f"{stem}.txt", "".join(lines))
                    else:
                        (fold / part / f"{stem}.txt").unlink(missing_ok=True)
        model = fold / "model.safetensors"
        held = [c for c in codes if fold_of[c] == g]
        t0 = time.time()
        if not model.is_file():
            cmd = [a.python, "-m", "ascent_train", "--data", str(fold.resolve()), "--val-data",
                   str((fold / "val").resolve()), "--init", str(a.pretrained.resolve()),
                   "--out", str(model.resolve()), "--epochs", str(a.epochs), "--lr", str(a.lr),
                   "--beta", str(a.beta), "--batch", str(a.batch), "--stride", str(a.stride), "--val-stride", str(a.stride),
                   "--patience", str(a.patience), "--calibrate", "--threads", str(a.threads),
                   "--seed", str(a.seed), "--quiet",
                   *[x for d in a.extra_data for x in ("--extra-data", str(d.resolve()))],
                   *(["--extra-stride", str(a.extra_stride)] if a.extra_data else []),
                   # The fields whose recordings train this fold (not those that only validate it):
                   # the weights list them.
                   *[x for c in codes if fold_of[c] != g and c not in validating for stem in fields[c]
                     for x in ("--field", str((a.real / "scenes" / f"{stem}.json").resolve()))],
                   "--note", (f"leave-one-field-out fold {g}: fine-tuned on real recordings of every field "
                              f"but {', '.join(held)}"
                              + (f" and {', '.join(validating)} (which validated, whole)" if validating else "")
                              + " (scripts/lofo.py)") if held else
                             ("fine-tuned on the real recordings of every field of scripts/ils-scenes.py "
                              "(traffic 2.13 calibration samples) with SIMULATED data mixed in (scripts/lofo.py --final)")]
            print(f"fold {g}: holds out {', '.join(held) or 'nothing'}; "
                  f"{'validates on ' + ', '.join(validating) + '; ' if validating else ''}{counts['train rows']} training rows, "
                  f"{counts['val rows']} validation rows; fine-tuning", file=sys.stderr, flush=True)
            with (fold / "train.log").open("w") as log:
                rc = subprocess.run(cmd, cwd=ROOT / "training", stdout=log, stderr=subprocess.STDOUT,
                                    env={**os.environ, "OMP_WAIT_POLICY": "PASSIVE"}).returncode
            if rc != 0:
                raise SystemExit(f"error: fold {g}: the trainer failed (exit {rc}); see {fold / 'train.log'}")
        timings[g] = trained_for(model) or round(time.time() - t0)
        key = {"model": stamp(model), "pretrained": stamp(a.pretrained), "ascent": stamp(Path(a.ascent)),
               "shipped": shipped, "top_k": a.top_k}
        if a.sim_test is not None:
            def sim_scores():
                m = eval_json(a.ascent, a.sim_test, "--weights", str(model))
                cv = eval_json(a.ascent, a.sim_test, *cv_args(cfg))
                v = [m["min_ade_km"], m["min_fde_km"], m["min_fde_km"] / cv["min_fde_km"]]
                if a.top_k is not None:
                    top = eval_json(a.ascent, a.sim_test, "--weights", str(model), "--top-k", str(a.top_k))
                    v.append(top["min_fde_km"] / cv["min_fde_km"])
                return v
            sim[g] = tuple(cached(fold / "sim-scores.json", key | {"sim_test": str(a.sim_test.resolve())},
                                  sim_scores))

        for code in held:
            score = fold / "score" / code
            score.mkdir(parents=True, exist_ok=True)
            for stem in fields[code]:
                link = score / f"{stem}.txt"
                if not link.exists():
                    link.symlink_to((a.real / "train" / f"{stem}.txt").resolve())
            def field_scores():
                v = {"field": code, "fold": g, "recordings": fields[code],
                     "tuned": eval_json(a.ascent, score, "--weights", str(model), "--calibration"),
                     "pretrained": eval_json(a.ascent, score, "--weights", str(a.pretrained)),
                     "default": eval_json(a.ascent, score, "--model", shipped) if shipped else None,
                     "cv": eval_json(a.ascent, score, *cv_args(cfg)),
                     "top": eval_json(a.ascent, score, "--weights", str(model), "--top-k", str(a.top_k))
                     if a.top_k is not None else None}
                v["tuned"]["calibration"].pop("best", None)  # a temperature chosen on the scored field
                return v
            recordings = [stamp(a.real / "train" / f"{stem}.txt") for stem in fields[code]]
            row = cached(fold / "score" / f"{code}.json", key | {"recordings": recordings}, field_scores)
            rows.append(row)
            r = row
            print(f"fold {g} {code}: {r['tuned']['windows']} windows; minFDE_{cfg['modes']} {r['tuned']['min_fde_km']:.3f} km "
                  f"= {r['tuned']['min_fde_km'] / r['cv']['min_fde_km']:.3f} x CV", file=sys.stderr, flush=True)

    report(a, rows, timings, sim)
    return 0


def report(a, rows: list[dict], timings: dict, sim: dict) -> None:
    rows.sort(key=lambda r: r["field"])
    k, top = a.cfg["modes"], a.top_k
    lines = ["| field | fold | windows | CV minADE / minFDE (km) | fine-tuned minADE / minFDE (km) | "
             "ADE / CV | FDE / CV | pretrained FDE / CV | KBTP-only FDE / CV |"
             + (f" fine-tuned, {top} most probable: ADE / CV | FDE / CV |" if top else ""),
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |" + (" --- | --- |" if top else "")]
    fde_ratio, ade_ratio, pre_ratio, def_ratio, top_ade, top_fde = [], [], [], [], [], []
    for r in rows:
        cv, t = r["cv"], r["tuned"]
        fr, ar = t["min_fde_km"] / cv["min_fde_km"], t["min_ade_km"] / cv["min_ade_km"]
        pr = r["pretrained"]["min_fde_km"] / cv["min_fde_km"]
        dr = r["default"]["min_fde_km"] / cv["min_fde_km"] if r["default"] else None
        fde_ratio.append(fr), ade_ratio.append(ar), pre_ratio.append(pr)
        if dr is not None:
            def_ratio.append(dr)
        extra = ""
        if top:
            ta, tf = r["top"]["min_ade_km"] / cv["min_ade_km"], r["top"]["min_fde_km"] / cv["min_fde_km"]
            top_ade.append(ta), top_fde.append(tf)
            extra = f" {ta:.3f} | {tf:.3f} |"
        lines.append(f"| {r['field']} | {r['fold']} | {t['windows']} | {cv['min_ade_km']:.3f} / {cv['min_fde_km']:.3f} | "
                     f"{t['min_ade_km']:.3f} / {t['min_fde_km']:.3f} | {ar:.3f} | {fr:.3f} | {pr:.3f} | "
                     f"{'—' if dr is None else f'{dr:.3f}'} |" + extra)
    if rows:
        med = statistics.median
        lines.append(f"| **median over {len(rows)} fields** | | | | | **{med(ade_ratio):.3f}** | "
                     f"**{med(fde_ratio):.3f}** | {med(pre_ratio):.3f} | "
                     f"{f'{med(def_ratio):.3f}' if def_ratio else '—'} |"
                     + (f" **{med(top_ade):.3f}** | **{med(top_fde):.3f}** |" if top else ""))
        n = sum(r["tuned"]["windows"] for r in rows)
        steps = len(rows[0]["tuned"]["per_step_km"])
        lines += ["", "Error per horizon, pooled over every field's windows (km):", "",
                  "| s ahead | " + " | ".join(str(round(a.cfg["fut_dt_s"] * (i + 1))) for i in range(steps)) + " |",
                  "| --- |" + " --- |" * steps]
        for v, label in ((("tuned", f"fine-tuned (min of {k})"),) + ((("top", f"its {top} most probable (min of {top})"),) if top else ())
                         + (("cv", "constant velocity"),)):
            pooled = [sum(r[v]["per_step_km"][i] * r[v]["windows"] for r in rows) / n for i in range(steps)]
            lines.append(f"| {label} | " + " | ".join(f"{x:.2f}" for x in pooled) + " |")
        # Pooled reliability: the fields' bins added up (count, hits, sum of p), then the ECE of that.
        bins = {}
        nll = 0.0
        for r in rows:
            c = r["tuned"]["calibration"]["as_given"]
            nll += c["nll"] * r["tuned"]["calibration"]["samples"]
            for b in c["bins"]:
                acc = bins.setdefault(b["lo"], [0, 0.0, 0.0])
                acc[0] += b["count"]
                acc[1] += b["hit_rate"] * b["count"]
                acc[2] += b["mean_p"] * b["count"]
        total = sum(v[0] for v in bins.values())
        ece = sum(abs(h - p) for _, h, p in bins.values()) / total
        lines += ["", f"Mode probabilities of the fine-tuned models (each with the temperature fitted on its "
                      f"validation split), pooled over {total} windows: NLL of the closest mode "
                      f"{nll / total:.3f} (uniform: ln {a.cfg['modes']} = {math.log(a.cfg['modes']):.3f}), ECE {ece:.3f} (10 bins of the top mode's "
                      f"probability)."]
    if sim:
        lines += ["", f"Each fold's model on the SIMULATED test set {a.sim_test} (minADE_{k} / minFDE_{k} km, "
                      "minFDE / CV" + (f"; minFDE_{top} of the {top} most probable / CV" if top else "") + "): "
                      + "; ".join(f"fold {g}: {v[0]:.3f} / {v[1]:.3f}, " + ", ".join(f"{x:.3f}" for x in v[2:])
                                  for g, v in sorted(sim.items(), key=lambda kv: str(kv[0])))]
    lines += ["", "Validation (the epoch and the temperature): " + (
        "the whole recordings of the next fold's fields (--val-fields)" if a.val_fields else
        f"the last {1 - TRAIN_FRACTION:.0%} of every training recording")]
    lines += ["", "Fine-tuning wall time per fold (s): " + ", ".join(f"{g}: {s}" for g, s in sorted(timings.items(), key=lambda kv: str(kv[0])))]
    name = "report-final" if a.no_folds else "report"
    write_whole(a.out / f"{name}.md", "\n".join(lines) + "\n")
    write_whole(a.out / f"{name}.json", json.dumps(rows, indent=1))
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
