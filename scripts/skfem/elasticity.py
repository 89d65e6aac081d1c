#!/usr/bin/env python3
"""Linear elasticity of a latchfem scene with scikit-fem: the identical
discrete system (same mesh, element, quadrature, loads and constraints).

    python scripts/skfem/elasticity.py SCENE.toml --out FILE.json [--quadrature latchfem|skfem]

Writes JSON: the nodal displacement (m) in latchfem's node order, the node
coordinates (to check the order), area-mean displacements and reactions of
the scene's groups, and wall times (s).

Discretisation, matched to latchfem (fem/src/element/mod.rs, surface.rs):
* TET4: P1, 1-point rule (exact). TET10: isoparametric P2 (``MeshTet2``),
  latchfem's 14-point degree-5 rule on every cell. latchfem uses it on
  curved cells and the 4-point rule on straight ones, where both rules are
  exact (degree-2 integrand), so the matrices agree to round-off.
* Faces: the 7-point degree-5 triangle rule; a ``force`` is a uniform
  traction force / area with the area from the same rule; a ``pressure``
  acts along the outward normal of the isoparametric face.
* Dirichlet: every node of the group's faces (corners and mid-edge nodes),
  eliminated.
"""

import argparse
import json
import sys
import time

import numpy as np
import skfem
from skfem.helpers import dot
from skfem.models.elasticity import lame_parameters, linear_elasticity

sys.path.insert(0, __import__("os").path.dirname(__file__))
import lfmesh  # noqa: E402
import lfscene  # noqa: E402


def cholesky_solver(name="auto"):
    """CHOLMOD through scikit-sparse if present, else SuperLU; or Intel
    MKL's PARDISO through pypardiso when ``name`` is "pardiso" (installed by
    scripts/skfem/setup-pardiso.sh, for the timing run of
    docs/crosscheck.md §4)."""
    if name == "pardiso":
        import pypardiso

        return (lambda a, b: pypardiso.spsolve(a.tocsr(), b)), "pardiso"
    try:
        from sksparse.cholmod import cholesky

        def solve(a, b):
            return cholesky(a.tocsc())(b)

        return solve, "cholmod"
    except ImportError:
        import scipy.sparse.linalg as sla

        return (lambda a, b: sla.spsolve(a.tocsc(), b)), "superlu"


def bases(lm, quadrature="latchfem"):
    """The vector basis with the stiffness rule of the mesh's cell kind."""
    elem = skfem.ElementVector(skfem.ElementTetP1() if lm.order == 1 else skfem.ElementTetP2())
    if quadrature == "latchfem":
        q = lfscene.tet_rule(1 if lm.order == 1 else 5)
        return skfem.Basis(lm.mesh, elem, quadrature=q)
    if quadrature == "deg2":
        # The 4-point rule on every cell: what CalculiX's C3D10 uses, also
        # on curved cells (for the three-way check of docs/crosscheck.md).
        return skfem.Basis(lm.mesh, elem, quadrature=lfscene.tet_rule(2))
    return skfem.Basis(lm.mesh, elem, intorder=1 if lm.order == 1 else 5)


def facet_basis(lm, basis, group):
    return skfem.FacetBasis(lm.mesh, basis.elem, facets=lm.facets(group),
                            quadrature=lfscene.tri_rule5())


@skfem.Functional
def _one(w):
    return 1.0 + 0.0 * w.x[0]


def area(fb):
    return _one.assemble(fb)


def load_vector(lm, basis, scene):
    f = np.zeros(basis.N)
    for ld in scene["load"]:
        fb = facet_basis(lm, basis, ld["group"])
        if "force" in ld:
            t = np.array(ld["force"], dtype=float) / area(fb)

            @skfem.LinearForm
            def trac(v, w):
                return t[0] * v[0] + t[1] * v[1] + t[2] * v[2]

            f += trac.assemble(fb)
        if "pressure" in ld:
            p = float(ld["pressure"])

            @skfem.LinearForm
            def pres(v, w):
                return -p * dot(w.n, v)

            f += pres.assemble(fb)
    return f


def dirichlet(lm, basis, scene):
    """Constrained DOFs and their values."""
    dofs = lm.vector_dofs(basis)
    x = np.zeros(basis.N)
    fixed = []
    for fx in scene["fix"]:
        nodes = lm.group_nodes(fx["group"])
        value = fx.get("value", [0.0, 0.0, 0.0])
        for c in fx["components"]:
            k = lfscene.COMPONENTS[c]
            fixed.append(dofs[nodes, k])
            x[dofs[nodes, k]] = value[k]
    return np.unique(np.concatenate(fixed)), x


def mean_displacement(lm, basis, group, u):
    fb = facet_basis(lm, basis, group)
    a = area(fb)
    uh = fb.interpolate(u)
    out = []
    for k in range(3):
        @skfem.Functional
        def comp(w):
            return w["u"][k]

        out.append(comp.assemble(fb, u=uh) / a)
    return out


def solve(scene, quadrature="latchfem", solver="auto"):
    t = {}
    t0 = time.perf_counter()
    lm = lfmesh.read(scene["mesh_path"])
    t["read"] = time.perf_counter() - t0
    mat = scene["material"]
    lam, mu = lame_parameters(mat["E"], mat["nu"])
    t0 = time.perf_counter()
    basis = bases(lm, quadrature)
    k = linear_elasticity(lam, mu).assemble(basis)
    f = load_vector(lm, basis, scene)
    fixed, x = dirichlet(lm, basis, scene)
    t["assembly"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    linsolve, solver_name = cholesky_solver(solver)
    u = skfem.solve(*skfem.condense(k, f, x=x, D=fixed), solver=linsolve)
    t["solve"] = time.perf_counter() - t0
    r = k @ u - f
    dofs = lm.vector_dofs(basis)
    out = {
        "tool": f"scikit-fem {skfem.__version__}",
        "solver": solver_name,
        "quadrature": quadrature,
        "element": "TET4" if lm.order == 1 else "TET10",
        "nodes": int(lm.points.shape[0]),
        "dofs": int(basis.N),
        "free_dofs": int(basis.N - len(fixed)),
        # Exact arrays go to raw little-endian float64 side files (see
        # write_arrays): JSON readers need not round-trip doubles exactly.
        "arrays": {"points": lm.points.ravel(), "displacement": u[dofs].ravel()},
        "mean_displacement": {g: mean_displacement(lm, basis, g, u)
                              for g in scene["output"]["mean_displacement"]},
        # Per fixed group: the components that group fixes, summed over
        # its nodes (latchfem's result.json convention).
        "reaction": {fx["group"]: [
            float(r[dofs[lm.group_nodes(fx["group"]), k]].sum())
            if c in fx["components"] else 0.0
            for k, c in enumerate("xyz")] for fx in scene["fix"]},
        "timings_s": t,
    }
    return out


def write_json(path, res):
    """Writes ``res`` as JSON; each ``res["arrays"][NAME]`` goes to
    ``PATH.NAME.f64`` (raw little-endian float64) and is replaced by that
    file name, so that the exact doubles reach the reader."""
    arrays = res.pop("arrays", {})
    res["array_files"] = {}
    for name, a in arrays.items():
        fname = f"{path}.{name}.f64"
        np.asarray(a, dtype="<f8").tofile(fname)
        res["array_files"][name] = fname
    with open(path, "w") as f:
        json.dump(res, f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--out", required=True)
    ap.add_argument("--quadrature", choices=["latchfem", "skfem", "deg2"], default="latchfem",
                    help="latchfem's rules (identical system), scikit-fem's own "
                         "degree-5 rule, or the 4-point rule everywhere (as CalculiX's C3D10)")
    ap.add_argument("--solver", choices=["auto", "pardiso"], default="auto",
                    help="CHOLMOD (else SuperLU), or MKL PARDISO through pypardiso")
    a = ap.parse_args()
    t0 = time.perf_counter()
    res = solve(lfscene.load(a.scene), a.quadrature, a.solver)
    res["timings_s"]["total"] = time.perf_counter() - t0
    res["timings_s"]["cpu"] = time.process_time()
    write_json(a.out, res)
    print(f"{a.scene}: scikit-fem {res['element']} {res['dofs']} DOFs "
          f"({res['free_dofs']} free), {res['solver']}, "
          + ", ".join(f"{k} {v:.3f} s" for k, v in res["timings_s"].items()))


if __name__ == "__main__":
    main()
