#!/usr/bin/env bash
# The browser tests: web/dist (web/build.sh) against the native rrr3 (RRR3_CLI, default
# target/debug/rrr3), in Debian's chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
exec node --test --test-concurrency=1 tests/browser.test.mjs
