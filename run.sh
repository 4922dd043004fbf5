#!/usr/bin/env bash
# Build the release binary if needed, then run every stage of a scenario:
#   ./run.sh scenarios/chess.toml [--out DIR] [--cells N] [--quiet]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
[[ $# -ge 1 ]] || { echo "usage: $0 SCENARIO.toml [imitate run options]" >&2; exit 2; }
cargo build --release --quiet --manifest-path "$here/Cargo.toml"
exec "$here/target/release/imitate" run "$@"
