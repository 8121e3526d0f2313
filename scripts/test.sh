#!/usr/bin/env bash
# The project's test command (README, .ci/run): installs the system packages the tests need
# when they are missing, checks formatting and lints, and runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."

# System packages the tests need (Debian names): g++ for meshoptimizer (the simulation's
# collision surface of fine scans), libclang-dev for qhull's bindings (the hull
# reference the epsilon tests compare against), libopenblas-dev and gfortran for clarabel's PSD
# cone (the `lmi` feature: the LMI cross-check of the contact forces), mesa-vulkan-drivers for
# lavapipe, the software Vulkan adapter the screenshot tests render on (under CI they fail
# rather than skip when no adapter is found), xvfb and x11-apps (xwd) for the app's window test.
PACKAGES=(g++ libclang-dev libopenblas-dev gfortran mesa-vulkan-drivers xvfb x11-apps)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  if ! { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"; }; then
    echo "error: could not install ${missing[*]}; install them and rerun" >&2
    exit 1
  fi
fi

# The shared real-world data must be there: tests fail loudly rather than skip without it.
data="${SEMGRASP_DATA:-../shared/data}"
if [ ! -f "$data/MANIFEST.md" ]; then
  echo "error: shared test data not found at $data (set SEMGRASP_DATA)" >&2
  exit 1
fi

# The built-in hands that are not the project's own are found on the hand search path, as a
# user's are: the shared data's hands folder.
export SEMGRASP_HANDS="${SEMGRASP_HANDS:-$(cd "$data/hands" && pwd)}"

cargo fmt --all --check
bash scripts/check-layers.sh
cargo clippy --workspace --all-targets --features lmi --locked -- -D warnings
cargo test --workspace --features lmi --locked
