#!/usr/bin/env bash
# The project's test command: installs what the tests need beyond Rust (headless Chromium
# and a TrueType font, for the replay and plot tests), then runs the whole test suite and the
# Python package's tests.
# Extra arguments go to `cargo test`.
#
# The suite builds in the release profile: that is the profile `cargo run --release --bin mission`
# (the README's first command) has already built, so only the test binaries are new. In the dev
# profile the workspace's dependencies would be built a second time (minutes on 2 cores), and
# the physics runs slower there anyway.
set -euo pipefail
cd "$(dirname "$0")/.."

need_chromium() { ! command -v chromium >/dev/null 2>&1; }
need_font() { ! fc-list 2>/dev/null | grep -qi dejavu; }
if need_chromium || need_font; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "scripts/test.sh: installing chromium and fonts-dejavu-core (Debian packages)" >&2
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium fonts-dejavu-core fontconfig >/dev/null
  else
    echo "scripts/test.sh: the replay and plot tests need 'chromium' and a TrueType font" \
      "(Debian: apt-get install chromium fonts-dejavu-core); install them or run as root" >&2
    exit 2
  fi
fi

cargo test --workspace --release --locked "$@"

# The Python package (crates/python): built into a venv from the same release build, then its
# pytest tests (docs/python.md).
bash scripts/test-python.sh
