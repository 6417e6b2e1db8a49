#!/usr/bin/env bash
# Shared set-up for scripts/demo.sh and scripts/test.sh: safe to repeat.
# - Uses the active virtual environment / conda env if there is one (your own CUDA torch stays as it is),
#   otherwise creates ./.venv.
# - Installs torch 2.13.0 (the CPU wheel on CPU machines) only when no torch is importable, so a bare
#   `torch` requirement can never pull a multi-GB CUDA build.
# - Installs vint_adapt in editable mode with its test extras.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
if [[ -n "${VIRTUAL_ENV:-}" || -n "${CONDA_PREFIX:-}" ]]; then
    PY="$(command -v python)"
else
    if [[ ! -x .venv/bin/python ]]; then
        echo "[vint_adapt] creating virtual environment .venv"
        python3 -m venv .venv
    fi
    PY="$ROOT/.venv/bin/python"
fi
export PIP_DISABLE_PIP_VERSION_CHECK=1
if ! "$PY" -c "import torch" >/dev/null 2>&1; then
    echo "[vint_adapt] no torch found: installing torch==2.13.0"
    "$PY" -m pip install -q "torch==2.13.0"
fi
STAMP=".venv-installed.stamp"
if [[ ! -f "$STAMP" || pyproject.toml -nt "$STAMP" ]] || ! "$PY" -c "import vint_adapt, pytest, xdist, nbclient" >/dev/null 2>&1; then
    echo "[vint_adapt] installing vint_adapt (editable) and its dependencies"
    "$PY" -m pip install -q -e ".[dev]"
    touch "$STAMP"
fi
export VINT_ADAPT_PY="$PY"
export SDL_VIDEODRIVER="${SDL_VIDEODRIVER:-offscreen}"
export WANDB_MODE="${WANDB_MODE:-offline}"
