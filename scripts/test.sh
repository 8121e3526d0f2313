#!/usr/bin/env bash
# The project's test command (README, .ci/run): installs the system packages the tests need
# when they are missing, checks formatting and lints, and runs every test.
set -euo pipefail
cd "$(dirname "$0")/.."

# System packages the tests need (Debian names): g++ for meshoptimizer (the simulation's
# collision surface of fine scans), libclang-dev for qhull's bindings (the hull
# reference the epsilon tests compare against), libopenblas-dev for clarabel's PSD cone
# (the `lmi` feature: the LMI cross-check of the contact forces), mesa-vulkan-drivers for
# lavapipe, the software Vulkan adapter the screenshot tests render on (under CI they fail
# rather than skip when no adapter is found), xvfb and x11-apps (xwd) for the app's window test.
PACKAGES=(g++ libclang-dev libopenblas-dev mesa-vulkan-drivers xvfb x11-apps)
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

# The lints ride on the test build: clippy's driver compiles the workspace's own crates while
# the dependencies are compiled by rustc as ever, so `clippy --all-targets -D warnings` needs no
# second, check-only build of every dependency. CLIPPY_ARGS is what `cargo clippy -- -D warnings`
# hands the driver (every target: the benches are built, not run). The targets are those of
# `--all-targets` but the test harnesses of the libraries that have no tests (`test = false`,
# `bench = false`: `--lib` and `--benches` would build one anyway), the Python module's among
# them, which the Python build lints. Exported: the Python build below reuses these compiled
# crates (the dev and test profiles are the same) and lints its own.
RUSTC_WORKSPACE_WRAPPER="$(command -v clippy-driver)" || {
  echo "error: clippy-driver not found (rustup component add clippy)" >&2
  exit 1
}
export RUSTC_WORKSPACE_WRAPPER CLIPPY_ARGS="-Dwarnings"
cargo test --workspace --bins --tests --benches --examples --features lmi --locked --no-run
cargo test --workspace --features lmi --locked

# The Python package (python/): built by maturin (`pip install ./python`, the dev profile so it
# shares this build's compiled dependencies) into a venv this script makes under target/, then
# its pytest tests, which compare it with the binary cargo test just built.
venv=target/py
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/pip" install -q --disable-pip-version-check "maturin>=1.9.4,<2" "pytest>=7" "numpy>=1.21" "mujoco>=3.1" "ray>=2.9"
PATH="$PWD/$venv/bin:$PATH" MATURIN_PEP517_ARGS="--profile dev --features lmi" \
  "$venv/bin/pip" install -q --disable-pip-version-check --no-build-isolation --force-reinstall --no-deps ./python
SEMGRASP_BIN="$PWD/target/debug/semgrasp" "$venv/bin/python" -m pytest -q python/tests
