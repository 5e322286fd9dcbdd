#!/usr/bin/env bash
# The browser the viewer's tests drive (python/tests/test_viewer.py): Debian's Chromium, which
# Playwright launches by its path (Playwright's own browser download is not needed). Installs it
# with apt-get when it is missing and this runs as root; otherwise says how to get it (the
# browser tests are then skipped, unless SNAKEPF_REQUIRE_BROWSER=1 makes that an error).
set -euo pipefail

for candidate in "${SNAKEPF_BROWSER:-}" chromium chromium-browser google-chrome; do
  if [ -n "$candidate" ] && command -v "$candidate" >/dev/null 2>&1; then
    echo "browser for the viewer tests: $(command -v "$candidate")"
    exit 0
  fi
done
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "installing Debian's chromium for the viewer tests"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
  echo "browser for the viewer tests: $(command -v chromium)"
  exit 0
fi
echo "no Chromium found: the viewer's browser tests will be skipped." \
  "Install one (Debian/Ubuntu: sudo apt-get install chromium) or set SNAKEPF_BROWSER to its path."
