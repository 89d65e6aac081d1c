//! Isoparametric tetrahedra (TET4, TET10), boundary triangles, and the
//! element kernels: Jacobians, physical gradients, stiffness, shape checks.
//!
//! Each cell kind names the quadrature rule that integrates its stiffness
//! exactly (TET4: 1 point; straight TET10: degree 2, 4 points) or to a stated
//! degree (curved TET10: degree 5, 14 points); see [`stiffness_rule`].

pub mod tet10;
pub mod tet4;
pub mod tri;

use std::sync::OnceLock;

use crate::error::{FemError, Result};
use crate::material::Material;
use crate::mesh::{CellKind, Mesh};
use crate::quadrature::{self, Rule};

/// Maximum nodes per cell.
pub const MAX_NODES: usize = 10;

/// Shape functions of `kind` at `xi` (`n.len() >= kind.nodes()`).
pub fn shape(kind: CellKind, xi: [f64; 3], n: &mut [f64]) {
    match kind {
        CellKind::Tet4 => tet4::shape(xi, n),
        CellKind::Tet10 => tet10::shape(xi, n),
    }
}

/// Reference gradients of `kind` at `xi`.
pub fn grad(kind: CellKind, xi: [f64; 3], dn: &mut [[f64; 3]]) {
    match kind {
        CellKind::Tet4 => tet4::grad(xi, dn),
        CellKind::Tet10 => tet10::grad(xi, dn),
    }
}

/// Shape values and reference gradients tabulated at the points of a rule.
#[derive(Clone, Debug)]
pub struct Tabulation {
    /// Cell kind.
    pub kind: CellKind,
    /// The rule.
    pub rule: Rule<3>,
    /// Shape values per point (first `kind.nodes()` entries used).
    pub n: Vec<[f64; MAX_NODES]>,
    /// Reference gradients per point.
    pub dn: Vec<[[f64; 3]; MAX_NODES]>,
}

impl Tabulation {
    /// Tabulates `kind` on the tetrahedron rule of degree `degree`.
    pub fn new(kind: CellKind, degree: usize) -> Self {
        let rule = quadrature::tet(degree);
        let mut n = Vec::with_capacity(rule.len());
        let mut dn = Vec::with_capacity(rule.len());
        for p in &rule.points {
            let mut nv = [0.0; MAX_NODES];
            let mut dv = [[0.0; 3]; MAX_NODES];
            shape(kind, *p, &mut nv);
            grad(kind, *p, &mut dv);
            n.push(nv);
            dn.push(dv);
        }
        Tabulation { kind, rule, n, dn }
    }
}

/// The quadrature (as a cached tabulation) for the stiffness of a cell:
/// TET4 → degree 1 (exact: constant integrand); affine TET10 → degree 2
/// (exact: the integrand is quadratic); curved TET10 → degree 5.
pub fn stiffness_rule(kind: CellKind, affine: bool) -> &'static Tabulation {
    static T4: OnceLock<Tabulation> = OnceLock::new();
    static T10A: OnceLock<Tabulation> = OnceLock::new();
    static T10C: OnceLock<Tabulation> = OnceLock::new();
    match (kind, affine) {
        (CellKind::Tet4, _) => T4.get_or_init(|| Tabulation::new(kind, 1)),
        (CellKind::Tet10, true) => {
            T10A.get_or_init(|| Tabulation::new(kind, tet10::STIFFNESS_DEGREE_AFFINE))
        }
        (CellKind::Tet10, false) => {
            T10C.get_or_init(|| Tabulation::new(kind, tet10::STIFFNESS_DEGREE_CURVED))
        }
    }
}

/// A degree-5 tabulation for loads, masses and error norms.
pub fn load_rule(kind: CellKind) -> &'static Tabulation {
    static T4: OnceLock<Tabulation> = OnceLock::new();
    static T10: OnceLock<Tabulation> = OnceLock::new();
    match kind {
        CellKind::Tet4 => T4.get_or_init(|| Tabulation::new(kind, 5)),
        CellKind::Tet10 => T10.get_or_init(|| Tabulation::new(kind, 5)),
    }
}

/// The corner pair of every node of `mesh`, for ordering its corner
/// graph ([`crate::linsolve::AnalysisOptions::corners`]): a corner node's
/// own index twice, a mid-edge node's two corners. `None` for TET4,
/// whose nodes are all corners. The pairs only steer the fill: any pairs
/// (say of a mesh whose cells disagree on an edge) still give a valid
/// ordering, hence the same factor to round-off.
pub fn corner_pairs(mesh: &Mesh) -> Option<Vec<[usize; 2]>> {
    if mesh.cell_kind != CellKind::Tet10 {
        return None;
    }
    let mut pairs: Vec<[usize; 2]> = (0..mesh.n_nodes()).map(|i| [i, i]).collect();
    for cell in mesh.cells.chunks_exact(10) {
        for (k, &[i, j]) in tet10::EDGES.iter().enumerate() {
            pairs[cell[4 + k]] = [cell[i], cell[j]];
        }
    }
    Some(pairs)
}

/// True if the cell's geometry is affine: always for TET4; for TET10 when
/// every mid-edge node lies at its edge's midpoint to 1e-10 of the edge length.
pub fn is_affine(kind: CellKind, x: &[[f64; 3]]) -> bool {
    match kind {
        CellKind::Tet4 => true,
        CellKind::Tet10 => tet10::EDGES.iter().enumerate().all(|(k, &[i, j])| {
            let mut d2 = 0.0;
            let mut l2 = 0.0;
            for c in 0..3 {
                let m = 0.5 * (x[i][c] + x[j][c]);
                d2 += (x[4 + k][c] - m).powi(2);
                l2 += (x[j][c] - x[i][c]).powi(2);
            }
            d2 <= 1e-20 * l2
        }),
    }
}

/// Jacobian J_ij = ∂x_i/∂ξ_j from nodal coordinates (m) and reference
/// gradients; returns (J, det J). det J is in m³ (reference volume 1/6).
#[inline]
pub fn jacobian(x: &[[f64; 3]], dn: &[[f64; 3]]) -> ([[f64; 3]; 3], f64) {
    let mut j = [[0.0; 3]; 3];
    for (xa, da) in x.iter().zip(dn) {
        for r in 0..3 {
            for c in 0..3 {
                j[r][c] += xa[r] * da[c];
            }
        }
    }
    let det = j[0][0] * (j[1][1] * j[2][2] - j[1][2] * j[2][1])
        - j[0][1] * (j[1][0] * j[2][2] - j[1][2] * j[2][0])
        + j[0][2] * (j[1][0] * j[2][1] - j[1][1] * j[2][0]);
    (j, det)
}

/// Physical gradients g_a = J^{-T} ∇_ξ N_a (1/m) into `g`; returns det J.
#[inline]
pub fn physical_gradients(x: &[[f64; 3]], dn: &[[f64; 3]], g: &mut [[f64; 3]]) -> f64 {
    let (j, det) = jacobian(x, dn);
    let inv_det = 1.0 / det;
    // Inverse of J (cofactor form); g_a,i = Σ_k dN_a/dξ_k (J^{-1})_{k i}.
    let ji = [
        [
            (j[1][1] * j[2][2] - j[1][2] * j[2][1]) * inv_det,
            (j[0][2] * j[2][1] - j[0][1] * j[2][2]) * inv_det,
            (j[0][1] * j[1][2] - j[0][2] * j[1][1]) * inv_det,
        ],
        [
            (j[1][2] * j[2][0] - j[1][0] * j[2][2]) * inv_det,
            (j[0][0] * j[2][2] - j[0][2] * j[2][0]) * inv_det,
            (j[0][2] * j[1][0] - j[0][0] * j[1][2]) * inv_det,
        ],
        [
            (j[1][0] * j[2][1] - j[1][1] * j[2][0]) * inv_det,
            (j[0][1] * j[2][0] - j[0][0] * j[2][1]) * inv_det,
            (j[0][0] * j[1][1] - j[0][1] * j[1][0]) * inv_det,
        ],
    ];
    for (ga, da) in g.iter_mut().zip(dn) {
        for i in 0..3 {
            ga[i] = da[0] * ji[0][i] + da[1] * ji[1][i] + da[2] * ji[2][i];
        }
    }
    det
}

/// Gathers the coordinates of the nodes of cell `c` into `x`.
#[inline]
pub fn cell_coords(mesh: &Mesh, c: usize, x: &mut [[f64; 3]; MAX_NODES]) {
    for (a, &n) in mesh.cell(c).iter().enumerate() {
        x[a] = mesh.nodes[n];
    }
}

/// Element stiffness K_e = ∫ Bᵀ D B dV (N/m) of a cell with node coordinates
/// `x` (m), into `ke` (row-major, (3N)², DOF 3a+i for node a, component i).
///
/// Uses [`stiffness_rule`]. Only b ≥ a blocks are computed and mirrored, so
/// `ke` is exactly symmetric. Returns the minimum det J over the points.
pub fn stiffness(kind: CellKind, x: &[[f64; 3]], mat: &Material, ke: &mut [f64]) -> f64 {
    let nn = kind.nodes();
    let nd = 3 * nn;
    let tab = stiffness_rule(kind, is_affine(kind, x));
    ke[..nd * nd].fill(0.0);
    let d = &mat.d;
    let mut g = [[0.0; 3]; MAX_NODES];
    let mut min_det = f64::INFINITY;
    for (q, w) in tab.rule.weights.iter().enumerate() {
        let det = physical_gradients(&x[..nn], &tab.dn[q][..nn], &mut g[..nn]);
        min_det = min_det.min(det);
        let s = w * det;
        // DB_b (6×3) for every node b: column j of B_b has the nonzeros
        // (row j: g_j), and the two shear rows.
        let mut db = [[[0.0; 3]; 6]; MAX_NODES];
        for b in 0..nn {
            let [gx, gy, gz] = g[b];
            for k in 0..6 {
                db[b][k][0] = d[k][0] * gx + d[k][4] * gz + d[k][5] * gy;
                db[b][k][1] = d[k][1] * gy + d[k][3] * gz + d[k][5] * gx;
                db[b][k][2] = d[k][2] * gz + d[k][3] * gy + d[k][4] * gx;
            }
        }
        for a in 0..nn {
            let [gx, gy, gz] = g[a];
            for b in a..nn {
                let m = &db[b];
                for j in 0..3 {
                    let k0 = gx * m[0][j] + gz * m[4][j] + gy * m[5][j];
                    let k1 = gy * m[1][j] + gz * m[3][j] + gx * m[5][j];
                    let k2 = gz * m[2][j] + gy * m[3][j] + gx * m[4][j];
                    ke[(3 * a) * nd + 3 * b + j] += s * k0;
                    ke[(3 * a + 1) * nd + 3 * b + j] += s * k1;
                    ke[(3 * a + 2) * nd + 3 * b + j] += s * k2;
                }
            }
        }
    }
    for r in 0..nd {
        for c in 0..r {
            // Lower triangle from the upper: blocks b < a, and within the
            // diagonal blocks the entries below the diagonal.
            if c / 3 < r / 3 {
                ke[r * nd + c] = ke[c * nd + r];
            }
        }
    }
    for a in 0..nn {
        for i in 0..3 {
            for j in 0..i {
                let (r, c) = (3 * a + i, 3 * a + j);
                ke[r * nd + c] = ke[c * nd + r];
            }
        }
    }
    min_det
}

/// Volume (m³) of a cell, integrated with its stiffness rule.
pub fn volume(kind: CellKind, x: &[[f64; 3]]) -> f64 {
    let nn = kind.nodes();
    let tab = stiffness_rule(kind, is_affine(kind, x));
    tab.rule
        .weights
        .iter()
        .enumerate()
        .map(|(q, w)| w * jacobian(&x[..nn], &tab.dn[q][..nn]).1)
        .sum()
}

/// Checks every cell for inversion and degeneracy.
///
/// A cell is degenerate when |volume| < 1e-12 L³ (L its longest corner
/// edge): [`FemError::DegenerateElement`]. It is inverted when det J < 0 at
/// any stiffness quadrature point or corner: [`FemError::InvertedElement`].
pub fn check_cells(mesh: &Mesh) -> Result<()> {
    use rayon::prelude::*;
    // The first bad cell in index order (deterministic), then its error.
    let bad = (0..mesh.n_cells())
        .into_par_iter()
        .find_first(|&c| check_cell(mesh, c).is_err());
    match bad {
        None => Ok(()),
        Some(c) => check_cell(mesh, c),
    }
}

fn check_cell(mesh: &Mesh, c: usize) -> Result<()> {
    let kind = mesh.cell_kind;
    let nn = kind.nodes();
    let mut x = [[0.0; 3]; MAX_NODES];
    cell_coords(mesh, c, &mut x);
    let mut l2max: f64 = 0.0;
    for i in 0..4 {
        for j in i + 1..4 {
            let d2: f64 = (0..3).map(|k| (x[i][k] - x[j][k]).powi(2)).sum();
            l2max = l2max.max(d2);
        }
    }
    let tags = || {
        mesh.cell(c)
            .iter()
            .map(|&n| mesh.node_tags[n])
            .collect::<Vec<_>>()
    };
    let vol = volume(kind, &x);
    let tol = 1e-12 * l2max.powf(1.5);
    if !(vol.abs() >= tol) {
        return Err(FemError::DegenerateElement {
            element: c,
            node_tags: tags(),
            volume: vol,
            tolerance: tol,
        });
    }
    let tab = stiffness_rule(kind, is_affine(kind, &x));
    let mut dn = [[0.0; 3]; MAX_NODES];
    let corner_dets = tet4::REF_NODES.iter().map(|p| {
        grad(kind, *p, &mut dn);
        jacobian(&x[..nn], &dn[..nn]).1
    });
    let qp_dets = (0..tab.rule.len()).map(|q| jacobian(&x[..nn], &tab.dn[q][..nn]).1);
    if let Some(det) = qp_dets.chain(corner_dets).find(|d| !(*d > 0.0)) {
        return Err(FemError::InvertedElement {
            element: c,
            node_tags: tags(),
            det_j: det,
        });
    }
    Ok(())
}
