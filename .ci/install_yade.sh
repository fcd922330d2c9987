#!/usr/bin/env bash
# Install YADE (Debian/Ubuntu package; 2023.02a on Debian 12) for the rocklab cross-check
# (validation/yade/). Idempotent: does nothing if `yade` is already on PATH.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != "0" ] && command -v sudo >/dev/null 2>&1; then SUDO="sudo"; fi
command -v yade >/dev/null 2>&1 || {
  $SUDO apt-get update
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y yade
}
yade --version | head -n 3
