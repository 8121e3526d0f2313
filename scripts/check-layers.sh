#!/usr/bin/env bash
# The architecture's one-way dependencies, as Cargo resolves them (README "Layout"): each crate
# must not reach the named crates through its normal (non-dev) dependency tree.
set -euo pipefail
cd "$(dirname "$0")/.."
fail=0
check() {
  local crate=$1; shift
  local tree
  tree=$(cargo tree --locked -p "$crate" -e normal --prefix none --features "" | awk '{print $1}' | sort -u)
  for banned in "$@"; do
    if grep -qx -- "$banned" <<<"$tree"; then
      echo "error: $crate depends on $banned (through: $(cargo tree --locked -p "$crate" -e normal -i "$banned" --prefix none | tail -n +2 | awk '{print $1}' | sort -u | tr '\n' ' '))" >&2
      fail=1
    fi
  done
  echo "layers: $crate reaches none of: $*"
}
GUI=(egui egui-wgpu egui-winit egui_plot winit rfd transform-gizmo)
CLI=(clap anyhow indicatif)
check semgrasp-core wgpu "${GUI[@]}" "${CLI[@]}" rusqlite rapier3d-f64 semgrasp-store semgrasp-render semgrasp-view semgrasp-app semgrasp-validate
check semgrasp-validate wgpu "${GUI[@]}" "${CLI[@]}" rusqlite semgrasp-store semgrasp-render semgrasp-view semgrasp-app
check semgrasp-store wgpu "${GUI[@]}" "${CLI[@]}" semgrasp-render semgrasp-view semgrasp-app
check semgrasp-render "${GUI[@]}" "${CLI[@]}" rusqlite semgrasp-core semgrasp-store semgrasp-view semgrasp-app
check semgrasp-view "${GUI[@]}" "${CLI[@]}" rusqlite semgrasp-store semgrasp-app
check semgrasp-app "${CLI[@]}"
check semgrasp-export wgpu "${GUI[@]}" "${CLI[@]}" rusqlite rapier3d-f64 semgrasp-store semgrasp-render semgrasp-view semgrasp-app semgrasp-validate
# The Python module: the library only (core and store), no GPU, GUI, CLI or physics check.
check semgrasp-python wgpu "${GUI[@]}" "${CLI[@]}" rapier3d-f64 semgrasp-render semgrasp-view semgrasp-app semgrasp-validate
# Inside the crates: no module import cycles (scripts/module-cycles.py lists the allowed ones).
python3 scripts/module-cycles.py || fail=1
exit $fail
