#!/usr/bin/env bash
# Install standup and everything its tests need on a fresh Debian/Ubuntu machine:
# Debian's chromium (browser test) and liburdfdom-tools (check_urdf), then a venv in .venv
# with the package and all its extras.
set -euo pipefail
cd "$(dirname "$0")"
if command -v apt-get >/dev/null 2>&1; then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  need=()
  command -v chromium >/dev/null 2>&1 || need+=(chromium)
  command -v check_urdf >/dev/null 2>&1 || need+=(liburdfdom-tools)
  if [ ${#need[@]} -gt 0 ]; then
    echo "install.sh: apt-get install ${need[*]}" >&2
    $sudo apt-get update -q >/dev/null
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q "${need[@]}" >/dev/null
  fi
fi
python3 -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e ".[all]"
echo "install.sh: done; run .venv/bin/standup --help" >&2
