#!/usr/bin/env bash
# Install the browser of the end-to-end test (tests/app/web/test_browser_e2e.py): Debian's `chromium`
# package at /usr/bin/chromium, with fonts-dejavu-core (the fonts the report pages name).
#
#   bash scripts/ci/install-chromium.sh
#
# Idempotent: does nothing when /usr/bin/chromium and the DejaVu fonts are there; otherwise runs
# `apt-get update` and installs both (needs root, or sudo). Playwright drives this browser
# (executable_path); `playwright install` is never needed. Everything goes to stderr.
set -euo pipefail

CHROMIUM=/usr/bin/chromium
FONT_DIR=/usr/share/fonts/truetype/dejavu
log() { echo "install-chromium: $*" >&2; }

if [[ -x "$CHROMIUM" && -d "$FONT_DIR" ]]; then
  log "$CHROMIUM and the DejaVu fonts are installed: nothing to do"
  exit 0
fi

if [[ "$(id -u)" == 0 ]]; then
  as_root() { "$@"; }
elif command -v sudo >/dev/null 2>&1; then
  as_root() { sudo "$@"; }
else
  log "$CHROMIUM is missing and this is neither root nor has sudo: install Debian's chromium package"
  exit 1
fi

log "installing chromium and fonts-dejavu-core (apt-get)"
export DEBIAN_FRONTEND=noninteractive
as_root apt-get update -q >&2
as_root apt-get install -y -q chromium fonts-dejavu-core >&2

if [[ ! -x "$CHROMIUM" ]]; then
  log "apt-get finished but $CHROMIUM is not there"
  exit 1
fi
log "installed: $("$CHROMIUM" --version 2>/dev/null || echo chromium)"
