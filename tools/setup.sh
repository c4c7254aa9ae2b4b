#!/usr/bin/env bash
# Installs everything regrasp needs on a fresh Debian machine. Idempotent: a second run
# checks and changes nothing. Called by `make setup`.
#   1. the Debian packages listed in tools/apt-packages.txt (needs root when any is missing);
#   2. the project virtualenv .venv from the pinned tools/requirements.txt.
set -euo pipefail
cd "$(dirname "$0")/.."

mapfile -t packages < <(grep -v '^\s*#' tools/apt-packages.txt | grep -v '^\s*$')
missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing Debian packages: ${missing[*]}"
  if [[ $(id -u) -ne 0 ]]; then
    echo "setup: error: packages missing and not running as root: ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

want=$(sha256sum tools/requirements.txt | cut -d' ' -f1)
have=$(cat .venv/.requirements.sha256 2>/dev/null || true)
if [[ ! -x .venv/bin/python || "$want" != "$have" ]]; then
  echo "setup: creating .venv from tools/requirements.txt"
  python3 -m venv .venv
  .venv/bin/pip install -q --disable-pip-version-check -r tools/requirements.txt
  echo "$want" > .venv/.requirements.sha256
fi
