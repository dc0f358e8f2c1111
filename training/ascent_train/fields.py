"""The real fields a model was trained at: the weights' `ascent.fields` metadata (a JSON list of
scene frames), which the Rust engine reads to say whether a `--scene` is a field the model saw
(src/weights/fields.rs). The trainer writes it (`--field SCENE.json`, added to what `--init`
lists); for weights made before it, this module adds it:

    python -m ascent_train.fields WEIGHTS                      # list the fields
    python -m ascent_train.fields WEIGHTS --add S.json ... [--out OUT]   # add fields, rewrite

The tensors and every other metadata key are kept as they are.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from safetensors import safe_open

from .export import write_safetensors

FIELDS_KEY = "ascent.fields"
#: The most fields one file may list and the longest name (src/weights/fields.rs, docs/LIMITS.md).
MAX_FIELDS = 1024
MAX_NAME_BYTES = 64
#: Two scenes of one name with origins this close are one field (another runway of the airport).
SAME_FIELD_KM = 10.0
FRAME_KEYS = ("name", "origin_lat_deg", "origin_lon_deg", "x_bearing_deg")


def check(entry: dict, where: str) -> dict:
    """One field as the metadata holds it: the four frame keys, checked as Rust checks them."""
    missing = [k for k in FRAME_KEYS if k not in entry]
    if missing:
        raise ValueError(f"{where}: not a scene: missing {', '.join(missing)}")
    e = {"name": str(entry["name"]), **{k: float(entry[k]) for k in FRAME_KEYS[1:]}}
    if not 1 <= len(e["name"].encode()) <= MAX_NAME_BYTES:
        raise ValueError(f"{where}: a name of {len(e['name'].encode())} bytes (1 to {MAX_NAME_BYTES})")
    if not (abs(e["origin_lat_deg"]) <= 90 and abs(e["origin_lon_deg"]) <= 180 and 0 <= e["x_bearing_deg"] < 360):
        raise ValueError(f"{where}: origin ({e['origin_lat_deg']}, {e['origin_lon_deg']}) or bearing "
                         f"{e['x_bearing_deg']} is out of range")
    return e


def read_scene(path: str | Path) -> dict:
    """The frame of a scene file (`scenes/*.json`, `ascent scene`; other keys ignored)."""
    try:
        d = json.loads(Path(path).read_text())
    except (OSError, ValueError) as e:
        raise ValueError(f"{path}: not a scene file: {e}") from e
    if not isinstance(d, dict):
        raise ValueError(f"{path}: not a scene file: not a JSON object")
    return check(d, str(path))


def from_metadata(meta: dict[str, str]) -> list[dict]:
    """The fields a weights file's metadata lists (none when the key is absent)."""
    if FIELDS_KEY not in meta:
        return []
    fields = json.loads(meta[FIELDS_KEY])
    if not isinstance(fields, list) or len(fields) > MAX_FIELDS:
        raise ValueError(f"metadata `{FIELDS_KEY}` is not a list of at most {MAX_FIELDS} scenes")
    return [check(f, f"metadata `{FIELDS_KEY}`: field {i}") for i, f in enumerate(fields)]


def _km(a: dict, b: dict) -> float:
    la, lb = math.radians(a["origin_lat_deg"]), math.radians(b["origin_lat_deg"])
    dlon = math.radians(b["origin_lon_deg"] - a["origin_lon_deg"])
    h = math.sin((lb - la) / 2) ** 2 + math.cos(la) * math.cos(lb) * math.sin(dlon / 2) ** 2
    return 2 * 6371.0088 * math.atan2(math.sqrt(min(h, 1.0)), math.sqrt(max(1.0 - h, 0.0)))


def merge(old: list[dict], new: list[dict]) -> list[dict]:
    """`old` then each of `new` that is not already there (same name, origins within
    SAME_FIELD_KM: one airport's two recordings on two runways are one field)."""
    out = list(old)
    for f in new:
        if not any(g["name"].lower() == f["name"].lower() and _km(f, g) <= SAME_FIELD_KM for g in out):
            out.append(f)
    if len(out) > MAX_FIELDS:
        raise ValueError(f"{len(out)} fields: at most {MAX_FIELDS}")
    return out


def to_metadata(fields: list[dict]) -> dict[str, str]:
    return {FIELDS_KEY: json.dumps(fields)} if fields else {}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("weights", type=Path)
    ap.add_argument("--add", nargs="+", default=[], metavar="SCENE", help="scene files of fields to add")
    ap.add_argument("--out", type=Path, default=None, help="write here (default: rewrite WEIGHTS)")
    a = ap.parse_args(argv)
    try:
        with safe_open(str(a.weights), framework="pt") as f:
            meta = dict(f.metadata() or {})
            tensors = {k: f.get_tensor(k) for k in f.keys()} if a.add else {}
        fields = merge(from_metadata(meta), [read_scene(p) for p in a.add])
    except (OSError, ValueError) as e:
        raise SystemExit(f"error: {e}")
    if a.add:
        out = a.out or a.weights
        write_safetensors(tensors, out, {**meta, **to_metadata(fields)})
        print(f"wrote {out}: {len(fields)} fields", file=sys.stderr)
    for f in fields:
        print(f"{f['name']}\t{f['origin_lat_deg']:.6f}\t{f['origin_lon_deg']:.6f}\t{f['x_bearing_deg']:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
