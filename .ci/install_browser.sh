#!/usr/bin/env bash
# Install Chromium (Debian/Ubuntu package) for the headless-browser test of the HTML report
# (tests/results/test_report_browser.py). Idempotent: does nothing if `chromium` (or
# `chromium-browser`) is already on PATH.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != "0" ] && command -v sudo >/dev/null 2>&1; then SUDO="sudo"; fi
command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1 || {
  $SUDO apt-get update
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium
}
(command -v chromium || command -v chromium-browser) | head -n 1
