"""One table from `ascent bench --json` files and the peers' JSON: the latency per batch size of
every run (median, or `--stat min_ms`), and the ratio ours/peer (below 1: ours is faster).

    python3 training/peers/compare.py --ours lavapipe.json llvmpipe.json cpu.json --peers peers.json
"""

import argparse
import json


def label(run):
    return f"{run['adapter']} [{run['backend']}]"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ours", nargs="+", required=True)
    ap.add_argument("--peers", required=True)
    ap.add_argument("--stat", default="median_ms", choices=["median_ms", "min_ms", "p90_ms"])
    a = ap.parse_args()
    ours = [json.load(open(p)) for p in a.ours]
    peers = json.load(open(a.peers))
    runs = ours + peers
    med = [{r["batch"]: r[a.stat] for r in run["results"]} for run in runs]
    batches = sorted({b for m in med for b in m})
    print(f"{a.stat} latency, ms (the other statistics and reps are in the JSON files)")
    for i, run in enumerate(runs):
        print(f"  [{i}] {label(run)}")
    cols = [f"[{i}]" for i in range(len(runs))]
    ratios = [(o, p) for o in range(len(ours)) for p in range(len(ours), len(runs))]
    head = ["B"] + cols + [f"[{o}]/[{p}]" for o, p in ratios]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for b in batches:
        cells = [str(b)] + [f"{m[b]:.3f}" if b in m else "-" for m in med]
        for o, p in ratios:
            cells.append(f"{med[o][b] / med[p][b]:.2f}" if b in med[o] and b in med[p] else "-")
        print("| " + " | ".join(cells) + " |")
    if a.stat == "median_ms":
        gf = [{r["batch"]: r["gflops"] for r in run["results"]} for run in runs]
        print("GFLOP/s at the median (FLOPs per aircraft as src/bench/flops.rs counts them)")
        print("| " + " | ".join(["B"] + cols) + " |")
        print("|" + "---|" * (len(cols) + 1))
        for b in batches:
            print("| " + " | ".join([str(b)] + [f"{g[b]:.1f}" if b in g else "-" for g in gf]) + " |")
        for i, run in enumerate(ours):
            if run.get("ceiling_gflops"):
                n = run.get("ceiling_n", "?")
                print(f"ceiling of [{i}]: the gemm crate on a {n}³ f32 product, same threads, same run: "
                      f"{run['ceiling_gflops']:.1f} GFLOP/s")


if __name__ == "__main__":
    main()
