#!/usr/bin/env bash
# One short benchmark run on a machine with a GPU (a few minutes): the bench timed on
# the GPU's EGL device and counted for that GPU's compiler target (sm_XX from
# nvidia-smi's compute capability), then a table of measured ns beside the model's
# cycles for every lobe variant, and a llvmpipe baseline when Mesa is there too.
# Record the card's name (printed first) with the numbers; never infer GPU numbers
# from CPU ones.
#
#   tools/gpu_bench.sh [OUTPUT_DIR]        (default: brdfx-out/gpu-bench)
set -euo pipefail
out="${1:-brdfx-out/gpu-bench}"
cd "$(dirname "$0")/.."
sm=""
if command -v nvidia-smi >/dev/null; then
    nvidia-smi --query-gpu=name,driver_version,compute_cap --format=csv,noheader
    cap=$(nvidia-smi --query-gpu=compute_cap --format=csv,noheader | head -1 | tr -d ' .')
    sm="sm_${cap}"
fi
python - <<'PY'
from brdfexplorer_export.backends import gl
try:
    print("GPU context:", gl.renderer(gl.device("gpu")))
except Exception as exc:
    raise SystemExit(f"no GPU EGL device: {exc}")
PY
mkdir -p "$out"
targets=(--target gpu)
case "$sm" in sm_75|sm_86|sm_89|sm_90) targets+=(--target "$sm") ;; esac
# the full bench on the GPU (cost, errors as the GPU computes them, stability matrix)
timeout 540 brdfx bench "${targets[@]}" --repeats 7 -o "$out/gpu" --json "$out/gpu.json"
# measured ns beside the model's cycles, per lobe variant (same run)
python - "$out/gpu.json" <<'PY'
import json, sys
res = json.load(open(sys.argv[1]))
gpus = [t for t in res["targets"] if t != "gpu"]
print(f"\n{res['renderer']}: timed ns per lobe evaluation beside the model's cycles")
print(f"{'variant':36s} {'ns':>8s} {'x pow':>6s}" + "".join(f" {t + ' cyc':>11s} {'x pow':>6s}" for t in gpus))
for e in res["methods"]:
    c = e["costs"]
    row = f"{e['id']:36s} {c['gpu']['ns']:8.3f} {c['gpu']['vs_pow']:6.2f}"
    row += "".join(f" {c[t]['cycles']:11g} {c[t]['vs_pow']:6.2f}" for t in gpus)
    print(row)
PY
# the same quick run on llvmpipe, if the machine has Mesa too, for a same-session baseline
timeout 120 brdfx bench --target llvmpipe --quick -o "$out/llvmpipe" --json "$out/llvmpipe.json" \
    || echo "(no llvmpipe device next to the GPU; GPU numbers only)"
