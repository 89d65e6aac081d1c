#!/usr/bin/env bash
# Side by side, whole processes, on this machine's 2 cores (issue 16,
# target 4; docs/crosscheck.md §4):
#   elasticity: `latchfem run` of a TET10 cantilever of about 220k DOFs
#   against scikit-fem's assembly plus an MKL PARDISO solve of the identical
#   system (same mesh, same quadrature: elasticity.py --solver pardiso),
#   in interleaved pairs; the tip displacements must agree to 1e-9.
# Usage: bash scripts/peers_timing.sh [PAIRS=2]
# Needs gmsh (scripts/setup.sh) and the venv with pypardiso
# (scripts/skfem/setup-pardiso.sh). Writes out/peers/.
set -euo pipefail
cd "$(dirname "$0")/.."
pairs=${1:-2}
out=out/peers
mkdir -p "$out"
bash scripts/skfem/setup-pardiso.sh >/dev/null
cargo build --release -q
lf=target/release/latchfem
py=target/venv-skfem/bin/python
mesh=$out/cantilever_tet10_lc395.msh
if [ ! -f "$mesh" ]; then
  # meshes/cantilever.geo at lc = 3.95 µm (h3 is 4.44 µm, 157,869 DOFs).
  gmsh meshes/cantilever.geo -setnumber lc 3.95e-6 -3 -order 2 -format msh41 -bin -o "$mesh" >/dev/null
fi
scene=$out/cantilever_220k.toml
sed "s#^mesh = .*#mesh = \"$(basename "$mesh")\"#" scripts/skfem/scenes/cantilever_tet10_h3.toml > "$scene"
wall() { # wall time of a command, s
  local t0 t1; t0=$(date +%s.%N); "$@" >/dev/null; t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc -l
}
echo "pair, latchfem_s, skfem_pardiso_s, ratio"
for i in $(seq "$pairs"); do
  tl=$(wall "$lf" run "$scene" --out "$out/lf")
  ts=$(wall "$py" scripts/skfem/elasticity.py "$scene" --solver pardiso --out "$out/sk.json")
  printf '%d, %.2f, %.2f, %.2f\n' "$i" "$tl" "$ts" "$(echo "$ts / $tl" | bc -l)"
done
"$py" - "$out/lf/result.json" "$out/sk.json" <<'PY'
import json, sys
lf = json.load(open(sys.argv[1])); sk = json.load(open(sys.argv[2]))
a = lf["mean_displacement"]["tip"]; b = sk["mean_displacement"]["tip"]
scale = max(abs(v) for v in a)
d = max(abs(x - y) for x, y in zip(a, b)) / scale
print(f"free DOFs {lf['free_dofs']} (scikit-fem {sk['free_dofs']}), solver {sk['solver']}; "
      f"latchfem phases {lf['timings_s']}; scikit-fem phases {sk['timings_s']}")
print(f"tip displacement: max |latchfem - scikit-fem| / max |u| = {d:.1e}")
sys.exit(0 if d <= 1e-9 else 1)
PY
