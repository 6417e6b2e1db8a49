#!/usr/bin/env bash
# The GPU benchmark set (issue #7), as one prepared call for a session that has the device machine.
#
#   bash benchmarks/gpu.sh --prepare   # here, once: a wheel of the one package the device image lacks
#                                      # (efficientnet_pytorch) into .whl/ (git-ignored via .git/info/exclude)
#   device run, carry [".whl"]:  bash benchmarks/gpu.sh     # ~5 min on an H100: installs .whl into /tmp/site,
#                                      # runs bench_model on cuda at batch 16 and 256, writes the JSONs to
#                                      # benchmarks/results/ (and a copy to $OUT when set)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ "${1:-}" = "--prepare" ]; then
    grep -qx '/.whl/' .git/info/exclude 2>/dev/null || echo '/.whl/' >> .git/info/exclude
    python3 -m pip wheel --no-deps -q -w .whl efficientnet_pytorch==0.7.1
    ls .whl
    exit 0
fi
if ! python3 -c "import efficientnet_pytorch" 2>/dev/null; then
    python3 -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --target /tmp/site .whl/*.whl
    export PYTHONPATH=/tmp/site${PYTHONPATH:+:$PYTHONPATH}
fi
export PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv
name=$(python3 -c "import torch; print(torch.cuda.get_device_name().replace(' ', '_'))")
for batch in 16 256; do
    python3 benchmarks/bench_model.py --device cuda --batch "$batch" --out "benchmarks/results/gpu_${name}_batch${batch}.json"
done
if [ -n "${OUT:-}" ]; then cp benchmarks/results/gpu_"${name}"_batch*.json "$OUT"/; fi
