"""`python -m ascent_train`: trains ASCENT on a TrajAir-layout folder and exports the weights.

The paper's recipe (section IV): Adam, lr 1e-3 halved after epochs 10 and 15 of 20, batch 32,
winner-takes-all smooth-L1 + cross-entropy. With fewer epochs the milestones stay at 1/2 and 3/4
of the run. For a new field: `--init` starts from pretrained weights (fine-tuning, usually with a
lower `--lr`), `--val-split-time` holds out the end of a recording, `--patience` stops early and
keeps the best epoch, `--scene` sets the frame the weights declare.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import random
import sys
import time
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from .config import Config, Scene
from .data import WindowSpec, concat, load_windows
from . import fields
from .export import load_weights, read_metadata, save_weights
from .calibrate import apply_temperature, calibrate, metadata as calibration_metadata
from .split import split_by_time, write_split
from .loss import DEFAULT_BETA_KM, min_ade_fde, wta_loss
from .model import Ascent


def milestones(epochs: int) -> list[int]:
    """Epochs after which lr halves: 10 and 15 of 20, proportionally for other lengths."""
    return sorted({max(1, round(epochs * 0.5)), max(1, round(epochs * 0.75))})


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


@torch.no_grad()
def evaluate(model: Ascent, hist: np.ndarray, fut: np.ndarray, batch: int = 1024) -> dict[str, float]:
    model.eval()
    ade, fde = [], []
    for i in range(0, len(hist), batch):
        h = torch.from_numpy(hist[i:i + batch])
        out = model(h)
        a, f = min_ade_fde(out["positions"], torch.from_numpy(fut[i:i + batch]))
        ade.append(a)
        fde.append(f)
    if not ade:
        return {"minADE": float("nan"), "minFDE": float("nan"), "n": 0}
    return {"minADE": torch.cat(ade).mean().item(), "minFDE": torch.cat(fde).mean().item(), "n": len(hist)}


def read_scene_frame(path: str | Path) -> Scene:
    """The frame of a scene file (the other fields are the simulator's), checked as the fields of
    `ascent.fields` are."""
    try:
        return Scene(**fields.read_scene(path))
    except ValueError as e:
        raise SystemExit(f"error: {e}")


def _deadline(hhmm: str | None) -> float | None:
    if not hhmm:
        return None
    h, m = (int(v) for v in hhmm.split(":"))
    now = time.localtime()
    return time.mktime((now.tm_year, now.tm_mon, now.tm_mday, h, m, 0, 0, 0, -1))


def _metadata(a, ms, train_dir, val_dir, train, val, elapsed, metrics, epochs_done) -> dict[str, str]:
    return {
        "ascent.training.data": str(train_dir),
        "ascent.training.val_data": str(val_dir),
        "ascent.training.train_samples": str(len(train)),
        "ascent.training.val_samples": str(len(val)),
        "ascent.training.stride": str(a.stride),
        "ascent.training.seed": str(a.seed),
        "ascent.training.epochs": str(epochs_done),
        "ascent.training.epochs_planned": str(a.epochs),
        "ascent.training.batch": str(a.batch),
        "ascent.training.lr": f"{a.lr} halved after epochs {ms}",
        "ascent.training.beta_km": str(a.beta),
        "ascent.training.time_s": f"{elapsed:.0f}",
        "ascent.training.val_minADE_km": f"{metrics['minADE']:.5f}",
        "ascent.training.val_minFDE_km": f"{metrics['minFDE']:.5f}",
        "ascent.training.torch": torch.__version__,
        **({"ascent.training.note": a.note} if a.note else {}),
        **({"ascent.training.init": str(a.init)} if a.init else {}),
        **({"ascent.training.split": a.split_note} if getattr(a, "split_note", None) else {}),
        **({"ascent.training.extra_data": a.extra_note} if getattr(a, "extra_note", None) else {}),
        **({"ascent.training.best_epoch": str(a.best_epoch)} if getattr(a, "best_epoch", None) is not None else {}),
        **fields.to_metadata(getattr(a, "fields", [])),
    }


def parse_args(argv=None):
    ap = argparse.ArgumentParser(prog="python -m ascent_train", description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True, help="folder with train/ and test/ (or give --val-data)")
    ap.add_argument("--val-data", help="validation folder (default: DATA/test)")
    ap.add_argument("--config", help="model config JSON (see training/configs/); default: --init's config")
    ap.add_argument("--init", help="start from these weights (fine-tuning); their config unless --config")
    ap.add_argument("--scene", help="scene JSON (scenes/*.json, `ascent scene`): the frame the weights declare")
    ap.add_argument("--field", action="append", default=[], metavar="SCENE",
                    help="scene JSON of a real field whose recordings are in the training data (repeat); "
                         "listed in the weights' ascent.fields with those --init lists (ascent_train.fields)")
    ap.add_argument("--val-split-time", type=float, default=None, metavar="FRACTION",
                    help="validate on the last FRACTION of DATA's windows in time (whole flights; a single "
                         "long flight is cut in time), instead of DATA/test or --val-data")
    ap.add_argument("--patience", type=int, default=None,
                    help="stop when validation minFDE has not improved for this many epochs; the best epoch's "
                         "weights are kept")
    ap.add_argument("--calibrate", action="store_true",
                    help="fit a temperature for the mode probabilities on the validation set and fold it into "
                         "the weights (ascent_train/calibrate.py)")
    ap.add_argument("--temperature", type=float, default=None, metavar="T",
                    help="fold this temperature into the weights instead of fitting one (a recipe carried "
                         "over from a run that chose it; the validation set then only reports)")
    ap.add_argument("--stop-after-epoch", type=int, default=None, metavar="N",
                    help="train epochs 1 to N of the --epochs schedule (its learning-rate steps unchanged) "
                         "and keep the last: a number of epochs chosen by an earlier run (0: the --init "
                         "model as it is)")
    ap.add_argument("--write-split", metavar="DIR",
                    help="with --val-split-time: write the rows of each side as DIR/train and DIR/val scene files "
                         "(what `ascent eval` scores at stride 1)")
    ap.add_argument("--extra-data", action="append", default=[], metavar="DIR",
                    help="more training windows from DIR (or DIR/train), added after the validation set is "
                         "chosen: they never validate. Repeatable. The data must be in the weights' frame "
                         "family (e.g. scripts/ils-scenes.py output: other runways in their own frames)")
    ap.add_argument("--extra-stride", type=int, default=None, help="stride of --extra-data (default: --stride)")
    ap.add_argument("--out", required=True, help="weights file to write (.safetensors)")
    ap.add_argument("--epochs", type=int, default=20)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--beta", type=float, default=DEFAULT_BETA_KM, metavar="KM",
                    help="smooth-L1's beta in km (docs/MODEL.md): below it an error weighs quadratically, so a "
                         "smaller beta weighs the short horizons' sub-kilometre errors more (default: 1)")
    ap.add_argument("--stride", type=int, default=1, help="take every n-th start frame of the training set")
    ap.add_argument("--val-stride", type=int, default=None, help="stride of the validation set (default: --stride)")
    ap.add_argument("--threads", type=int, default=None, help="torch CPU threads")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-steps", type=int, default=None, help="stop each epoch after this many steps (smoke tests)")
    ap.add_argument("--deadline", default=None,
                    help="HH:MM local time: skip the remaining epochs when the next one would end after it "
                         "(the weights of the last finished epoch are kept; the metadata says so)")
    ap.add_argument("--no-cache", action="store_true", help="do not cache the windows as .npz")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    ap.add_argument("--note", default=None, help="free text stored as ascent.training.note (say where the data came from)")
    return ap.parse_args(argv)


def main(argv=None) -> dict:
    a = parse_args(argv)
    if not (0.001 <= a.beta <= 100.0):
        raise SystemExit(f"--beta must be between 0.001 and 100 km, got {a.beta}")
    if a.threads:
        torch.set_num_threads(a.threads)
    seed_everything(a.seed)
    if not a.config and not a.init:
        raise SystemExit("give --config CONFIG.json or --init WEIGHTS")
    init = load_weights(a.init) if a.init else None
    try:
        a.fields = fields.merge(fields.from_metadata(read_metadata(a.init)) if a.init else [],
                                [fields.read_scene(p) for p in a.field])
    except ValueError as e:
        raise SystemExit(f"error: {e}")
    config = Config.load(a.config) if a.config else init.config
    if a.scene:
        config.scene = read_scene_frame(a.scene)
    data_scene = Path(a.data) / "scene.json"
    if data_scene.is_file() and read_scene_frame(data_scene) != config.scene:
        print(f"warning: {data_scene} is not the frame the weights will declare ({config.scene.name}); "
              f"give --scene {data_scene} if the data are in that frame", file=sys.stderr)
    if a.val_split_time is not None and a.val_data:
        raise SystemExit("--val-split-time and --val-data both choose the validation set: give one")
    if a.write_split and a.val_split_time is None:
        raise SystemExit("--write-split needs --val-split-time")
    if a.patience is not None and a.patience < 1:
        raise SystemExit(f"--patience must be at least 1, got {a.patience}")
    if a.temperature is not None and (a.calibrate or not 0.05 <= a.temperature <= 20.0):
        raise SystemExit(f"--temperature {a.temperature}: between 0.05 and 20, and not with --calibrate")
    if a.stop_after_epoch is not None:
        if a.patience is not None:
            raise SystemExit("--stop-after-epoch and --patience both choose the epoch: give one")
        if not 0 <= a.stop_after_epoch <= a.epochs:
            raise SystemExit(f"--stop-after-epoch {a.stop_after_epoch}: between 0 and --epochs ({a.epochs})")
        if a.stop_after_epoch == 0 and a.init is None:
            raise SystemExit("--stop-after-epoch 0 keeps the --init model: give --init")
    extra_dirs = []
    for d in map(Path, a.extra_data):
        d = d / "train" if (d / "train").is_dir() else d
        if not d.is_dir():
            raise SystemExit(f"--extra-data {d}: no such folder")
        extra_dirs.append(d)
    model = Ascent(config)
    if init is not None:
        # strict: a --config whose shapes differ from the pretrained weights is an error, before
        # any data is read
        model.load_state_dict(init.state_dict(), strict=True)
    out = Path(a.out)
    log_path = out.with_suffix(".log.jsonl")
    out.parent.mkdir(parents=True, exist_ok=True)
    log = open(log_path, "w")

    def record(entry: dict) -> None:
        log.write(json.dumps(entry) + "\n")
        log.flush()

    data = Path(a.data)
    train_dir = data / "train" if (data / "train").is_dir() else data
    val_dir = Path(a.val_data) if a.val_data else data / "test"
    t0 = time.time()
    a.split_note = None
    if a.val_split_time is not None:
        # One stride for both sides: the split is of one set of windows.
        spec = WindowSpec.from_config(config, a.stride)
        split = split_by_time(load_windows(train_dir, spec, cache=not a.no_cache), spec, a.val_split_time)
        train, val, val_dir = split.train, split.val, train_dir
        a.split_note = split.describe()
        print(a.split_note, file=sys.stderr)
        if a.write_split:
            rows = write_split(split, spec, a.write_split)
            print(f"wrote the split to {a.write_split}/{{train,val}}: {rows['train']} / {rows['val']} rows",
                  file=sys.stderr)
    else:
        train = load_windows(train_dir, WindowSpec.from_config(config, a.stride), cache=not a.no_cache)
        val = load_windows(val_dir, WindowSpec.from_config(config, a.val_stride or a.stride), cache=not a.no_cache)
    if a.extra_data:
        extra = []
        for d in extra_dirs:
            w = load_windows(d, WindowSpec.from_config(config, a.extra_stride or a.stride), cache=not a.no_cache)
            print(f"extra training data: {len(w)} samples from {len(w.files)} files ({d})", file=sys.stderr)
            extra.append(w)
        a.extra_note = f"{len(train)} samples of {train_dir} + " + " + ".join(
            f"{len(w)} of {d}" for w, d in zip(extra, extra_dirs))
        train = concat([train, *extra])
    print(f"train: {len(train)} samples from {len(train.files)} files ({train_dir}); "
          f"val: {len(val)} samples ({val_dir}); {time.time() - t0:.1f} s", file=sys.stderr)
    if len(train) == 0:
        raise SystemExit(f"no training windows in {train_dir} (tracks shorter than the {WindowSpec.from_config(config).span}-frame span?)")

    opt = torch.optim.Adam(model.parameters(), lr=a.lr)
    ms = milestones(a.epochs)
    sched = torch.optim.lr_scheduler.MultiStepLR(opt, milestones=ms, gamma=0.5)
    record({"event": "start", "args": vars(a), "config": json.loads(config.to_json()), "milestones": ms,
            "train_samples": len(train), "val_samples": len(val), "torch": torch.__version__,
            "threads": torch.get_num_threads(), "host": platform.node()})
    gen = torch.Generator().manual_seed(a.seed)
    hist_all, fut_all = torch.from_numpy(train.hist), torch.from_numpy(train.fut)
    start = time.time()
    seen = 0
    metrics = {}
    deadline = _deadline(a.deadline)
    epochs_done = 0
    a.best_epoch = None
    best_fde, stale, best_metrics = float("inf"), 0, {}
    if a.patience and init is not None:
        # Epoch 0 is the pretrained model itself: fine-tuning must beat it to be kept.
        metrics = evaluate(model, val.hist, val.fut)
        best_fde, a.best_epoch = metrics["minFDE"], 0
        record({"event": "init", "val_minADE_km": metrics["minADE"], "val_minFDE_km": metrics["minFDE"]})
        print(f"before fine-tuning: val minADE_{config.modes} {metrics['minADE']:.4f} km, "
              f"minFDE_{config.modes} {metrics['minFDE']:.4f} km", file=sys.stderr)
        save_weights(model, out, _metadata(a, ms, train_dir, val_dir, train, val, 0.0, metrics, 0))
        best_metrics = metrics
    last_epoch = a.epochs if a.stop_after_epoch is None else a.stop_after_epoch
    if last_epoch == 0:
        metrics = evaluate(model, val.hist, val.fut)
    for epoch in range(1, last_epoch + 1):
        if deadline and epochs_done and time.time() + (time.time() - start) / epochs_done > deadline:
            record({"event": "deadline", "epochs_done": epochs_done, "skipped_epochs": a.epochs - epochs_done})
            print(f"deadline {a.deadline}: stopping after {epochs_done} of {a.epochs} epochs", file=sys.stderr)
            break
        model.train()
        order = torch.randperm(len(train), generator=gen)
        steps = math.ceil(len(train) / a.batch)
        if a.max_steps:
            steps = min(steps, a.max_steps)
        # A bar only on a terminal: into a log its carriage-return frames are noise (the epoch's line
        # below says the same once).
        bar = tqdm(range(steps), desc=f"epoch {epoch}/{a.epochs}", disable=a.quiet or not sys.stderr.isatty(),
                   file=sys.stderr, mininterval=5.0)
        tot, n = 0.0, 0
        t_epoch = time.time()
        for s in bar:
            idx = order[s * a.batch:(s + 1) * a.batch]
            out_ = model(hist_all[idx])
            loss, parts = wta_loss(out_["positions"], out_["scores"], fut_all[idx], a.beta)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            tot += loss.item() * len(idx)
            n += len(idx)
            if s % 50 == 0:
                bar.set_postfix(loss=f"{tot / n:.4f}", reg=f"{parts['reg']:.4f}", cls=f"{parts['cls']:.3f}")
        seen += n
        train_s = time.time() - t_epoch
        metrics = evaluate(model, val.hist, val.fut)
        entry = {"event": "epoch", "epoch": epoch, "lr": opt.param_groups[0]["lr"], "train_loss": tot / max(n, 1),
                 "samples": n, "samples_per_s": n / train_s, "epoch_s": time.time() - t_epoch,
                 "val_minADE_km": metrics["minADE"], "val_minFDE_km": metrics["minFDE"],
                 "elapsed_s": time.time() - start}
        record(entry)
        epochs_done = epoch
        print(f"epoch {epoch}: loss {entry['train_loss']:.4f}, {entry['samples_per_s']:.0f} samples/s, "
              f"val minADE_{config.modes} {metrics['minADE']:.4f} km, minFDE_{config.modes} {metrics['minFDE']:.4f} km",
              file=sys.stderr)
        if a.patience:
            if metrics["minFDE"] < best_fde:
                best_fde, a.best_epoch, stale, best_metrics = metrics["minFDE"], epoch, 0, metrics
                save_weights(model, out, _metadata(a, ms, train_dir, val_dir, train, val, time.time() - start,
                                                   metrics, epochs_done))
            else:
                stale += 1
                if stale >= a.patience:
                    record({"event": "early_stop", "epoch": epoch, "best_epoch": a.best_epoch})
                    print(f"no improvement for {stale} epochs: stopping; keeping epoch {a.best_epoch}",
                          file=sys.stderr)
                    break
        else:
            # A finished epoch is always on disk, so an interrupted run still leaves a usable model.
            save_weights(model, out, _metadata(a, ms, train_dir, val_dir, train, val, time.time() - start,
                                               metrics, epochs_done))
        sched.step()
    elapsed = time.time() - start
    final = model
    if a.patience and a.best_epoch is not None:
        # The best epoch's weights are on disk already.
        final, metrics = load_weights(out), best_metrics
    meta = _metadata(a, ms, train_dir, val_dir, train, val, elapsed, metrics, epochs_done)
    if a.calibrate:
        r = calibrate(final, val.hist, val.fut)
        meta.update(calibration_metadata(r, f"validation set of this run ({val_dir})"))
        record({"event": "calibrate", **r})
        print(f"calibrated: T = {r['temperature']:.4f}, NLL of the closest mode {r['nll_before']:.4f} -> "
              f"{r['nll_after']:.4f}", file=sys.stderr)
    elif a.temperature is not None:
        r = apply_temperature(final, a.temperature, val.hist, val.fut)
        meta.update(calibration_metadata(r, f"carried over (--temperature), not fitted; NLL on {val_dir}"))
        record({"event": "temperature", **r})
        print(f"temperature T = {a.temperature:.4f} folded in (carried over): NLL of the closest mode on the "
              f"validation set {r['nll_before']:.4f} -> {r['nll_after']:.4f}", file=sys.stderr)
    save_weights(final, out, meta)
    record({"event": "done", "weights": str(out), "time_s": elapsed, "samples_seen": seen,
            "best_epoch": a.best_epoch, **metrics})
    log.close()
    print(f"wrote {out} ({elapsed:.0f} s); log {log_path}", file=sys.stderr)
    return {"time_s": elapsed, **metrics}
