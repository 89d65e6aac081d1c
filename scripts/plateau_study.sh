#!/usr/bin/env bash
# The "plateau" mesh study of docs/verification/plateau.md: the deflection at
# 0.5, 5 and 10 mN on meshes whose size is h_c over the whole contact patch
# (halfcyl.geo's d_c > 0) instead of growing from the contact line.
#
#   scripts/plateau_study.sh OUTDIR [SCENE...]
#
# SCENE: plane-quarter and/or pair-quarter (default: both). Writes
# OUTDIR/plateau.csv with one row per mesh and force; meshes and the fig9
# outputs stay in OUTDIR/<scene>_<name>/. Needs gmsh (scripts/setup.sh) and
# builds latchfem in release mode. The families (HC and G below) are the
# ones the report quotes; add rows to the list to extend them.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
[ $# -ge 1 ] || { echo "usage: plateau_study.sh OUTDIR [SCENE...]" >&2; exit 2; }
OUT="$1"; shift
SCENES=("$@")
[ ${#SCENES[@]} -gt 0 ] || SCENES=(plane-quarter pair-quarter)
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)

cargo build --release --quiet --manifest-path "$ROOT/Cargo.toml"
BIN="$ROOT/target/release/latchfem"
[ -n "${CARGO_TARGET_DIR:-}" ] && BIN="$CARGO_TARGET_DIR/release/latchfem"

# name hc_m g dc_m: the plateau family (hc refined at fixed g, d_c), one
# level with the growth halved, and the committed graded law (d_c = 0) at
# s = 1 for comparison.
FAMILY=(
  "p56 56e-9 0.25 0.4e-6"
  "p40 40e-9 0.25 0.4e-6"
  "p28 28e-9 0.25 0.4e-6"
  "p20 20e-9 0.25 0.4e-6"
  "p28g 28e-9 0.125 0.4e-6"
  "graded 7e-9 0.25 0"
)
CSV="$OUT/plateau.csv"
echo "scene,mesh,hc_m,g,dc_m,free_dofs,force_N,deflection_m,wall_s" > "$CSV"
for scene in "${SCENES[@]}"; do
  for entry in "${FAMILY[@]}"; do
    read -r name hc g dc <<<"$entry"
    dir="$OUT/${scene}_$name"
    mkdir -p "$dir"
    bash "$ROOT/scripts/mesh.sh" custom "$dir/mesh.msh" "$scene" 2 \
      a 22.8e-6 wc 6e-6 hc "$hc" g "$g" hf 5e-6 nz 18 zratio 8 dc "$dc" >/dev/null
    t0=$(date +%s.%N)
    "$BIN" fig9 --scene "$scene" --mesh "$dir/mesh.msh" \
      --forces 0.0005,0.005,0.01 --out "$dir" >"$dir/fig9.log" 2>&1
    t1=$(date +%s.%N)
    python3 - "$dir/fig9.json" "$scene" "$name" "$hc" "$g" "$dc" \
      "$t0" "$t1" >>"$CSV" <<'EOF'
import json, sys
path, scene, name, hc, g, dc, t0, t1 = sys.argv[1:]
wall = float(t1) - float(t0)
d = json.load(open(path))
for r in d["rows"]:
    print(f"{scene},{name},{hc},{g},{dc},{d['free_dofs']},{r['force_N']},{r['deflection_fem_m']},{wall:.2f}")
EOF
    echo "  $scene $name: $(tail -n 2 "$CSV" | head -n 1 | cut -d, -f6,8)"
  done
done
echo "wrote $CSV"
