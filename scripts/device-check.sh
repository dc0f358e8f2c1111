#!/usr/bin/env bash
# The one device check (docs/GPU.md), on a machine with an NVIDIA GPU, its driver and Python with
# PyTorch (CUDA), no Rust toolchain and no network. Needs device-kit/ from scripts/device-kit.sh
# (a release `ascent`, the GPU test binaries, Debian's libvulkan1). In order:
#   1. the Vulkan loader from the kit, and the adapter (`ascent info`);
#   2. the GPU test suite on the real adapter, in both kernel families and in the GPU family
#      with subgroup reductions (ASCENT_REQUIRE_GPU=1);
#   3. `ascent bench --backend gpu` at B = 1, 32, 1024, 4096, 16384 for both kernel families,
#      and the GPU family with f16 weights (ASCENT_WEIGHTS=f16) and subgroup reductions
#      (ASCENT_REDUCTIONS=subgroup), each alone and together, and with 4-row register blocks
#      (ASCENT_BLOCK_ROWS=4);
#   4. the same model in PyTorch on CUDA (eager and CUDA-graph replay, fp32), outputs checked
#      against ours first (training/bench_peers.py);
# and writes device-check.json and device-check.log under $OUT when it is set (else runs/device).
# Each step is bounded in time; the whole run stays under 8 minutes. BATCHES overrides the batch
# sizes (a trial run on a CPU adapter, say: BATCHES=1,32).
set -uo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-runs/device}
mkdir -p "$out"
log="$out/device-check.log"
exec > >(tee "$log") 2>&1
start=$(date +%s)
say() { echo "== $* ($(( $(date +%s) - start )) s)"; }
[ -f device-kit/bin.tar.xz ] || { echo "no device-kit/bin.tar.xz: run scripts/device-kit.sh first and carry device-kit"; exit 2; }
kit=$(mktemp -d "${TMPDIR:-/tmp}/ascent-kit.XXXXXX")
trap 'rm -rf "$kit"' EXIT
tar -xJf device-kit/bin.tar.xz -C "$kit"
cp -r device-kit/gl "$kit/gl"
echo "kit built from commit $(cat device-kit/commit 2>/dev/null || echo '?'); tree at $(git rev-parse HEAD 2>/dev/null || echo '?')"

say "1/4 the Vulkan loader and the adapter"
if ! ldconfig -p | grep -q libvulkan.so.1; then
  for f in "$kit"/gl/*.deb; do dpkg -x "$f" /; done
  ldconfig
fi
if [ -z "${VK_DRIVER_FILES:-}" ] && [ -f /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json ]; then
  export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
fi
export WGPU_BACKEND=vulkan ASCENT_REQUIRE_GPU=1
nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv || true
timeout 60 "$kit/bin/ascent" info | tee "$out/info.txt"

say "2/4 the GPU tests on the real adapter: cpu family, gpu family, gpu family with subgroups"
tests_ok=1
for kr in cpu-workgroup gpu-workgroup gpu-subgroup; do
  k=${kr%-*} r=${kr#*-}
  for t in "$kit"/bin/test-*; do
    # With subgroups, the tests of the forward pass and its ops (the rest does not reduce).
    case "$r-$(basename "$t")" in
      subgroup-test-gpu_forward|subgroup-test-gpu_ops|subgroup-test-gpu_subgroup|workgroup-*) ;;
      *) continue ;;
    esac
    if ! ASCENT_KERNELS=$k ASCENT_REDUCTIONS=$r timeout 120 "$t" --test-threads 2 -q; then
      echo "FAILED: $(basename "$t") with ASCENT_KERNELS=$k ASCENT_REDUCTIONS=$r"
      tests_ok=0
    fi
  done
done

say "3/4 ascent bench --backend gpu: both kernel families; f16 weights and subgroup reductions"
batches=${BATCHES:-1,32,1024,4096,16384}
# kernels-weights-reductions-block rows
runs="cpu-f32-workgroup-8 gpu-f32-workgroup-8 gpu-f16-workgroup-8 gpu-f32-subgroup-8 gpu-f16-subgroup-8 gpu-f32-workgroup-4"
for run in $runs; do
  IFS=- read -r k f r b <<< "$run"
  extra=()
  [ "$run" = gpu-f32-workgroup-8 ] && extra=(--dump-io "$out/io.safetensors" --save-weights "$out/weights.safetensors")
  ASCENT_KERNELS=$k ASCENT_WEIGHTS=$f ASCENT_REDUCTIONS=$r ASCENT_BLOCK_ROWS=$b timeout 150 "$kit/bin/ascent" bench --backend gpu \
    --batch "$batches" --reps 20 --warmup 5 --min-time-s 0.5 --max-time-s 5 --json "${extra[@]}" \
    > "$out/bench-$run.json" || echo "FAILED: bench with ASCENT_KERNELS=$k ASCENT_WEIGHTS=$f ASCENT_REDUCTIONS=$r ASCENT_BLOCK_ROWS=$b"
done

say "4/4 PyTorch on CUDA (eager, CUDA graph), checked against ours first"
python3 -c 'import torch; print("torch", torch.__version__, "cuda", torch.version.cuda, torch.cuda.get_device_name(0))' || true
timeout 150 python3 training/bench_peers.py --weights "$out/weights.safetensors" --io "$out/io.safetensors" \
  --batch "$batches" --peers cuda-eager,cuda-graph --reps 20 --warmup 5 --min-time-s 0.5 --max-time-s 5 \
  --json-out "$out/peers.json" || echo "FAILED: the PyTorch CUDA peers"

say "summary"
# shellcheck disable=SC2086
python3 - "$out" "$tests_ok" $runs <<'PY'
import json, os, sys
out, tests_ok, runs = sys.argv[1], sys.argv[2] == "1", sys.argv[3:]
def load(name):
    try:
        with open(os.path.join(out, name)) as f:
            return json.load(f)
    except Exception as e:
        return {"error": f"{name}: {e}"}
doc = {"tests_passed": tests_ok, "bench": {r: load(f"bench-{r}.json") for r in runs},
       "pytorch_cuda": load("peers.json")}
with open(os.path.join(out, "device-check.json.tmp"), "w") as f:
    json.dump(doc, f, indent=2)
os.replace(os.path.join(out, "device-check.json.tmp"), os.path.join(out, "device-check.json"))
print("tests passed:", tests_ok)
PY
rm -f "$out/io.safetensors" "$out/weights.safetensors"
say "done"
