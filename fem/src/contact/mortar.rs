//! Mortar (weighted-gap) contact constraints, one per slave corner node.
//!
//! # Formulation
//! The contact pressure is discretised as λ_h = Σ_j λ_j ψ_j with ψ_j the
//! piecewise-linear hat function of slave corner node j (the barycentric
//! coordinate of each slave face; on TRI6 faces the mid-edge nodes carry no
//! multiplier). These are the standard (not the dual) mortar multipliers of
//! Wohlmuth (Acta Numerica 20 (2011) 569, §3-4; the dual basis is her SIAM
//! J. Numer. Anal. 38 (2000) 989), and the weighted gap is that of Popp, Gee
//! and Wall (IJNME 79 (2009) 1354, §3.2), here in small strain. The
//! P2-displacement / P1-pressure pairing keeps every ∫ψ_j dA > 0, unlike
//! node-to-surface contact with TET10, whose consistent corner-node forces
//! vanish under uniform pressure.
//!
//! The gap at a slave point x_s is measured along the outward normal n_m of
//! its closest master point x_m (fixed geometry):
//! g = (x_s − x_m)·n_m + (u(x_s) − u(x_m))·n_m. For a rigid plane with unit
//! normal n pointing into the body's side and a point p0 on it,
//! g = (x_s − p0)·n + u(x_s)·n.
//! Weighted gap of node j: g̃_j = ∫ ψ_j g dA = G_j u + g̃0_j (m³), with
//! G_j the constraint row (m²) and A_j = ∫ ψ_j dA its area (m²); the
//! node's mean gap is g̃_j / A_j (m). Conditions: g̃_j ≥ 0, λ_j ≥ 0,
//! λ_j g̃_j = 0.
//!
//! # Integration
//! Against a master surface the integrals are taken on the segments of
//! [`super::segment`]: cells of the slave face on each of which the master
//! face is one, each integrated with the degree-[`SLAVE_DEGREE`] triangle
//! rule (Puso and Laursen, CMAME 193 (2004) 601; Popp, Gee and Wall 2009,
//! §4). The master point of each integration point is its closest-point
//! projection onto the cell's master face (`super::projection`).
//! Against a rigid plane the slave face is one segment.
//!
//! What is exact: on flat slave and master faces the integrands are
//! polynomials of degree ≤ 3 on every cell, so G_j, g̃0_j and A_j are exact
//! to round-off, and the contact patch test (uniform pressure through
//! non-matching meshes, `tests/contact_patch.rs`) passes to round-off.
//! What is approximated: on curved (TRI6) faces the area element and the
//! projection are not polynomial (the degree-5 rule's error is of higher
//! order than the geometric error of the quadratic surface), and the cell
//! boundaries are the straight images of the master faces' linear
//! sub-triangles (an O(h²κ) misplacement of the master-face edges; see
//! [`super::segment`]).
//!
//! A master face is a partner of a slave face only where it is the closest
//! master face (within [`HIDDEN_FRACTION`] of its diameter): faces behind
//! the closest one (the far side of a thin body, say) are not integrated.

use std::collections::{BTreeMap, HashMap};

use super::projection::{face_coords, face_normal, project_on_face_from, FaceGrid, OnFace};
use super::segment::{master_face_cells, Cell, SlavePlane, REF_NODES};
use crate::element::tri;
use crate::error::{FemError, Result};
use crate::mesh::{GroupDim, Mesh};
use crate::quadrature::{self, Rule};
use crate::vec3::{dot, norm, scale, sub};

/// The master side of a contact pair.
#[derive(Clone, Debug, PartialEq)]
pub enum Master {
    /// A physical surface of another (or the same) body.
    Surface(String),
    /// A rigid frictionless plane through `point` (m) with unit `normal`
    /// pointing into the side where the body is.
    RigidPlane {
        /// A point on the plane, m.
        point: [f64; 3],
        /// Normal, pointing towards the body (normalised on use).
        normal: [f64; 3],
    },
}

/// A contact pair.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactPair {
    /// Slave physical surface (carries the multipliers and quadrature).
    pub slave: String,
    /// Master surface or rigid plane.
    pub master: Master,
}

/// One weighted-gap constraint (slave corner node j).
#[derive(Clone, Debug)]
pub struct ConstraintRow {
    /// Slave node index.
    pub node: usize,
    /// Position of the slave node, m.
    pub x: [f64; 3],
    /// DOF indices of the row's nonzeros (sorted).
    pub dofs: Vec<usize>,
    /// Coefficients of G_j, m².
    pub coef: Vec<f64>,
    /// Weighted initial gap g̃0_j, m³.
    pub g0: f64,
    /// A_j = ∫ ψ_j dA over the paired part of the slave surface, m².
    pub area: f64,
    /// ∫ ψ_j n_m dA, m² (the contact resultant is Σ_j λ_j n_area_j on the slave).
    pub n_area: [f64; 3],
    /// Element depth under the node: the smallest height 3V/A_face of the
    /// cells under its adjacent slave faces (the depth of the underlying
    /// element, as ANSYS's FKN and FTOLN use it; on the needle elements
    /// along a contact line it is the small in-plane size, not the face's
    /// length), m.
    pub depth: f64,
    /// Gap of the node point itself, m.
    pub nodal_gap: f64,
}

/// All constraint rows of one or several contact pairs.
#[derive(Clone, Debug, Default)]
pub struct MortarOperator {
    /// The rows.
    pub rows: Vec<ConstraintRow>,
    /// Points of the slave faces' own degree-[`SLAVE_DEGREE`] rule, in all
    /// (they give the face areas and element depths).
    pub slave_points: usize,
    /// Integration points that found a master point and carry the weighted
    /// gaps: on the segments against a master surface, the slave faces'
    /// own points against a rigid plane.
    pub paired_points: usize,
    /// Integration cells (segments) against master surfaces.
    pub segments: usize,
}

/// Quadrature degree on slave faces and on each integration cell: exact for
/// the degree-3 integrands ψ_j N_a of flat faces, with a margin for curved ones.
pub const SLAVE_DEGREE: usize = 5;

/// A master face whose distance from a slave face's overlap exceeds the
/// closest master face's by more than this fraction of its diameter is
/// hidden behind the closest one and is not a partner. On a smooth master
/// surface the neighbours of the closest face differ from it by O(h²κ) at
/// a shared overlap; a second sheet (the far side of a thin body) is a
/// thickness away.
pub const HIDDEN_FRACTION: f64 = 0.01;

/// How far (in reference coordinates) beyond its edges a master face's
/// smooth extension is used for a cell's points: the cells of curved faces
/// overreach their master face by O(h²κ), a few percent of the face at most;
/// an iterate a quarter of the face outside is a failed Newton start, not an
/// overreach, and is replaced by the clamped projection.
const EXTENSION_LIMIT: f64 = 0.25;

/// One integration point of a slave face with its master point.
#[derive(Copy, Clone, Debug)]
struct PairedPoint {
    /// ψ_j of the slave face's three corners.
    psi: [f64; 3],
    /// Weight times area element, m².
    da: f64,
    /// Outward unit normal n_m of the master at x_m.
    normal: [f64; 3],
    /// Slave shape values at the point (first 3 or 6).
    slave_shape: [f64; 6],
    /// x_s − x_m, m.
    dx: [f64; 3],
    /// The master face and its shape values at x_m (none for a rigid plane).
    master: Option<MasterShape>,
}

/// A master face and its shape values at a master point.
#[derive(Copy, Clone, Debug)]
struct MasterShape {
    face: usize,
    shape: [f64; 6],
}

/// A master surface, prepared for the segmentation: per face of its grid
/// (in the grid's order) the nodal coordinates, the outward unit normals at
/// the nodes, the outward sign of the node order and the diameter.
struct SurfaceMaster {
    grid: FaceGrid,
    x: Vec<[[f64; 3]; 6]>,
    node_normals: Vec<[[f64; 3]; 6]>,
    sign: Vec<f64>,
    diameter: Vec<f64>,
}

/// The master side of one pair.
enum MasterSide {
    Plane { point: [f64; 3], normal: [f64; 3] },
    Surface(SurfaceMaster),
}

/// A master point: position (m) and outward unit normal.
struct MasterPoint {
    x: [f64; 3],
    normal: [f64; 3],
    shape: Option<MasterShape>,
}

/// What the build shares across pairs.
struct Context<'a> {
    mesh: &'a Mesh,
    orientation: Vec<f64>,
    face_cells: Vec<usize>,
    rule: Rule<2>,
}

/// Per slave corner node: the row being accumulated.
struct Acc {
    coef: HashMap<usize, f64>,
    g0: f64,
    area: f64,
    n_area: [f64; 3],
    depth: f64,
}

impl MortarOperator {
    /// Builds the rows of `pairs` on `mesh`.
    pub fn new(mesh: &Mesh, pairs: &[ContactPair]) -> Result<Self> {
        let face_cells = crate::surface::face_cells(mesh)?;
        let ctx = Context {
            mesh,
            orientation: crate::surface::orientation_of(mesh, &face_cells),
            face_cells,
            rule: quadrature::tri(SLAVE_DEGREE),
        };
        let mut op = MortarOperator::default();
        for pair in pairs {
            op.add_pair(&ctx, pair)?;
        }
        Ok(op)
    }

    /// Adds the rows of one pair. A pair that pairs nothing is an error
    /// even when another pair does.
    fn add_pair(&mut self, ctx: &Context, pair: &ContactPair) -> Result<()> {
        let mesh = ctx.mesh;
        let paired_before = self.paired_points;
        let slave = mesh.group(&pair.slave, GroupDim::Surface)?;
        let (master, master_name) = match &pair.master {
            Master::Surface(name) => {
                let g = mesh.group(name, GroupDim::Surface)?;
                let sm = SurfaceMaster::new(mesh, &g.members, &ctx.orientation);
                (MasterSide::Surface(sm), name.clone())
            }
            Master::RigidPlane { point, normal } => {
                let len = norm(*normal);
                if !(len > 0.0 && len.is_finite()) {
                    return Err(FemError::InvalidParameter {
                        name: "rigid_plane.normal".into(),
                        value: format!("{normal:?}"),
                        expected: "a non-zero finite vector".into(),
                    });
                }
                let side = MasterSide::Plane {
                    point: *point,
                    normal: [normal[0] / len, normal[1] / len, normal[2] / len],
                };
                (side, "rigid plane".to_string())
            }
        };
        // The faces' paired points in parallel (each face reads the mesh
        // and the master only), then accumulated in face order, so that
        // the sums are those of a sequential loop.
        use rayon::prelude::*;
        let faces: Vec<(FacePoints, FaceSums)> = slave
            .members
            .par_iter()
            .map(|&f| {
                let fp = slave_face_points(ctx, &master, f);
                let sums = FaceSums::new(mesh.face(f).len(), &fp.points);
                (fp, sums)
            })
            .collect();
        let mut acc: BTreeMap<usize, Acc> = BTreeMap::new();
        for (&f, (fp, sums)) in slave.members.iter().zip(&faces) {
            self.slave_points += fp.slave_points;
            self.segments += fp.segments;
            self.paired_points += fp.points.len();
            let depth = {
                let c = ctx.face_cells[f];
                let mut xc = [[0.0; 3]; crate::element::MAX_NODES];
                crate::element::cell_coords(mesh, c, &mut xc);
                3.0 * crate::element::volume(mesh.cell_kind, &xc[..mesh.cell_kind.nodes()])
                    / fp.area
            };
            accumulate(mesh, &mut acc, f, depth, sums);
        }
        drop(faces);
        if self.paired_points == paired_before {
            let search_m = match &master {
                MasterSide::Surface(sm) => sm.grid.max_diameter,
                MasterSide::Plane { .. } => f64::INFINITY,
            };
            return Err(FemError::ContactNoOverlap {
                slave: pair.slave.clone(),
                master: master_name,
                search_m,
            });
        }
        for (node, a) in acc {
            if a.area <= 0.0 {
                continue;
            }
            let mut entries: Vec<(usize, f64)> =
                a.coef.into_iter().filter(|(_, v)| *v != 0.0).collect();
            entries.sort_unstable_by_key(|e| e.0);
            let p = mesh.nodes[node];
            let nodal_gap = match master.closest(ctx, p) {
                Some(mp) => dot(sub(p, mp.x), mp.normal),
                None => a.g0 / a.area,
            };
            self.rows.push(ConstraintRow {
                node,
                x: p,
                dofs: entries.iter().map(|e| e.0).collect(),
                coef: entries.iter().map(|e| e.1).collect(),
                g0: a.g0,
                area: a.area,
                n_area: a.n_area,
                depth: a.depth,
                nodal_gap,
            });
        }
        Ok(())
    }
}

/// One slave face's paired integration points, its area (m², its own
/// rule) and what it counted.
struct FacePoints {
    points: Vec<PairedPoint>,
    area: f64,
    slave_points: usize,
    segments: usize,
}

/// The paired integration points of slave face `f`.
fn slave_face_points(ctx: &Context, master: &MasterSide, f: usize) -> FacePoints {
    let mesh = ctx.mesh;
    let k = mesh.face(f).len();
    let x = face_coords(mesh, f);
    let mut out = FacePoints {
        points: Vec::new(),
        area: 0.0,
        slave_points: 0,
        segments: 0,
    };
    for (p, w) in ctx.rule.iter() {
        let (xs, nv) = tri::map(&x[..k], *p);
        let da = w * norm(nv);
        out.area += da;
        out.slave_points += 1;
        if let MasterSide::Plane { .. } = master {
            if let Some(mp) = master.closest(ctx, xs) {
                out.points.push(paired_point(*p, da, xs, k, &mp));
            }
        }
    }
    if let MasterSide::Surface(sm) = master {
        out.segments += sm.segment_points(ctx, &x[..k], &mut out.points);
    }
    out
}

/// The paired point at slave reference coordinates `xi` (position `xs`, m;
/// weighted area element `da`, m²) of a slave face of `k` nodes.
fn paired_point(xi: [f64; 2], da: f64, xs: [f64; 3], k: usize, mp: &MasterPoint) -> PairedPoint {
    let mut slave_shape = [0.0; 6];
    tri::shape(xi, &mut slave_shape[..k]);
    PairedPoint {
        psi: [1.0 - xi[0] - xi[1], xi[0], xi[1]],
        da,
        normal: mp.normal,
        slave_shape,
        dx: sub(xs, mp.x),
        master: mp.shape,
    }
}

/// Per node and direction (up to 6 nodes of a face), m².
type NodeSums = [[f64; 3]; 6];

/// One slave face's integrals per corner c (its hat function ψ_c), summed
/// over its paired points before they join the rows (so the rows see a
/// few sums per face instead of every point):
/// ∫ψ_c (x_s − x_m)·n_m, ∫ψ_c, ∫ψ_c n_m, ∫ψ_c N_a^s n_m per slave node a
/// and ∫ψ_c N_b^m n_m per master face and node b.
struct FaceSums {
    /// m³.
    g0: [f64; 3],
    /// m².
    area: [f64; 3],
    /// m².
    n_area: [[f64; 3]; 3],
    slave: [NodeSums; 3],
    /// Per master face met (in order of first meeting).
    master: Vec<(usize, [NodeSums; 3])>,
}

impl FaceSums {
    fn new(k: usize, points: &[PairedPoint]) -> Self {
        let mut s = FaceSums {
            g0: [0.0; 3],
            area: [0.0; 3],
            n_area: [[0.0; 3]; 3],
            slave: [[[0.0; 3]; 6]; 3],
            master: Vec::new(),
        };
        for q in points {
            let nm = q.normal;
            let m = q.master.as_ref().map(|ms| {
                match s.master.iter().position(|(face, _)| *face == ms.face) {
                    Some(i) => i,
                    None => {
                        s.master.push((ms.face, [[[0.0; 3]; 6]; 3]));
                        s.master.len() - 1
                    }
                }
            });
            for c in 0..3 {
                let wj = q.psi[c] * q.da;
                if wj == 0.0 {
                    continue;
                }
                s.g0[c] += wj * dot(q.dx, nm);
                s.area[c] += wj;
                for d in 0..3 {
                    s.n_area[c][d] += wj * nm[d];
                }
                for a in 0..k {
                    for d in 0..3 {
                        s.slave[c][a][d] += wj * q.slave_shape[a] * nm[d];
                    }
                }
                if let (Some(i), Some(ms)) = (m, &q.master) {
                    let mc = &mut s.master[i].1[c];
                    for (b, row) in mc.iter_mut().enumerate() {
                        for d in 0..3 {
                            row[d] += wj * ms.shape[b] * nm[d];
                        }
                    }
                }
            }
        }
        s
    }
}

/// Adds the integrals of slave face `f` to the rows of its corners:
/// G_j += ∫ψ_j (N_a^s − N_b^m) n_m, g̃0_j, A_j, ∫ψ_j n_m; `depth` (m) is
/// the depth of the cell under the face.
fn accumulate(mesh: &Mesh, acc: &mut BTreeMap<usize, Acc>, f: usize, depth: f64, s: &FaceSums) {
    let nodes = mesh.face(f);
    for (c, &nj) in nodes[..3].iter().enumerate() {
        let e = acc.entry(nj).or_insert_with(|| Acc {
            coef: HashMap::new(),
            g0: 0.0,
            area: 0.0,
            n_area: [0.0; 3],
            depth: f64::INFINITY,
        });
        e.depth = e.depth.min(depth);
        if s.area[c] == 0.0 {
            continue;
        }
        e.g0 += s.g0[c];
        e.area += s.area[c];
        for d in 0..3 {
            e.n_area[d] += s.n_area[c][d];
        }
        for (a, &na) in nodes.iter().enumerate() {
            for d in 0..3 {
                *e.coef.entry(3 * na + d).or_insert(0.0) += s.slave[c][a][d];
            }
        }
        for (face, m) in &s.master {
            for (b, &nb) in mesh.face(*face).iter().enumerate() {
                for d in 0..3 {
                    *e.coef.entry(3 * nb + d).or_insert(0.0) -= m[c][b][d];
                }
            }
        }
    }
}

impl MasterSide {
    /// The closest master point of `p` (m): on a master surface, the
    /// closest-point projection if it lies inside its face (None otherwise
    /// or if no face is near); on a rigid plane, the foot of the normal.
    fn closest(&self, ctx: &Context, p: [f64; 3]) -> Option<MasterPoint> {
        let mesh = ctx.mesh;
        match self {
            MasterSide::Plane { point, normal } => {
                let d = dot(sub(p, *point), *normal);
                Some(MasterPoint {
                    x: sub(p, scale(d, *normal)),
                    normal: *normal,
                    shape: None,
                })
            }
            MasterSide::Surface(sm) => {
                let pr = sm.grid.closest(mesh, p)?;
                if !pr.inside {
                    return None;
                }
                let s = ctx.orientation[pr.face];
                let mut shape = [0.0; 6];
                tri::shape(pr.xi, &mut shape[..mesh.face(pr.face).len()]);
                Some(MasterPoint {
                    x: pr.x,
                    normal: scale(s, pr.normal),
                    shape: Some(MasterShape {
                        face: pr.face,
                        shape,
                    }),
                })
            }
        }
    }
}

impl SurfaceMaster {
    /// The faces `faces` of `mesh` with their outward `orientation` (±1 per
    /// mesh face).
    fn new(mesh: &Mesh, faces: &[usize], orientation: &[f64]) -> Self {
        let grid = FaceGrid::new(mesh, faces);
        let n = grid.faces().len();
        let (mut x, mut node_normals) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let (mut sign, mut diameter) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for &f in grid.faces() {
            let k = mesh.face(f).len();
            let xf = face_coords(mesh, f);
            let s = orientation[f];
            let mut nn = [[0.0; 3]; 6];
            for a in 0..k {
                nn[a] = scale(s, face_normal(&xf[..k], REF_NODES[a]));
            }
            let mut d: f64 = 0.0;
            for a in 0..k {
                for b in 0..k {
                    d = d.max(norm(sub(xf[a], xf[b])));
                }
            }
            x.push(xf);
            node_normals.push(nn);
            sign.push(s);
            diameter.push(d);
        }
        SurfaceMaster {
            grid,
            x,
            node_normals,
            sign,
            diameter,
        }
    }

    /// The paired points of the slave face with nodes `xs` (3 or 6, m) on
    /// the integration cells of the master faces near it (appended to
    /// `points`, cell after cell); returns the number of cells.
    fn segment_points(
        &self,
        ctx: &Context,
        xs: &[[f64; 3]],
        points: &mut Vec<PairedPoint>,
    ) -> usize {
        let mesh = ctx.mesh;
        let ks = xs.len();
        let Some(plane) = SlavePlane::new([xs[0], xs[1], xs[2]]) else {
            return 0;
        };
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in xs {
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let mut cells: Vec<Cell> = Vec::new();
        let mut n_cells = 0;
        for i in self.grid.near(lo, hi) {
            let i = i as usize;
            let f = self.grid.faces()[i];
            let km = mesh.face(f).len();
            let xm = &self.x[i][..km];
            let mut images = [None; 6];
            for (a, im) in images[..km].iter_mut().enumerate() {
                *im = plane.image(xm[a], self.node_normals[i][a]);
            }
            cells.clear();
            if !master_face_cells(&images[..km], km, &mut cells) || cells.is_empty() {
                continue;
            }
            if self.hidden(mesh, i, xs, &cells) {
                continue;
            }
            n_cells += cells.len();
            for cell in &cells {
                for (p, w) in ctx.rule.iter() {
                    let v = cell.at(p[0], p[1]);
                    // The rule's weights sum to 1/2, the reference triangle's area.
                    let weight = w * 2.0 * cell.area;
                    let (x, nv) = tri::map(xs, v.s);
                    let on = self.project(i, km, x, v.m);
                    let mut shape = [0.0; 6];
                    tri::shape(on.xi, &mut shape[..km]);
                    let mp = MasterPoint {
                        x: on.x,
                        normal: scale(self.sign[i], on.normal),
                        shape: Some(MasterShape { face: f, shape }),
                    };
                    points.push(paired_point(v.s, weight * norm(nv), x, ks, &mp));
                }
            }
        }
        n_cells
    }

    /// Projection of `x` (m) onto grid face `i` (of `km` nodes), from the
    /// cell's interpolated master coordinates `guess`, onto the face's
    /// smooth extension; clamped to the face if the extension's iterate
    /// strays beyond [`EXTENSION_LIMIT`].
    fn project(&self, i: usize, km: usize, x: [f64; 3], guess: [f64; 2]) -> OnFace {
        let xm = &self.x[i][..km];
        let on = project_on_face_from(xm, x, guess, false);
        let far = EXTENSION_LIMIT;
        if on.xi[0] < -far || on.xi[1] < -far || on.xi[0] + on.xi[1] > 1.0 + far {
            project_on_face_from(xm, x, guess, true)
        } else {
            on
        }
    }

    /// Whether grid face `i` is hidden behind a closer master face at the
    /// overlap `cells` of the slave face with nodes `xs`: its distance from
    /// the overlap's centroid exceeds the closest master face's by more than
    /// [`HIDDEN_FRACTION`] of its diameter.
    fn hidden(&self, mesh: &Mesh, i: usize, xs: &[[f64; 3]], cells: &[Cell]) -> bool {
        let (mut a, mut cs, mut cm) = (0.0, [0.0; 2], [0.0; 2]);
        for c in cells {
            let v = c.at(1.0 / 3.0, 1.0 / 3.0);
            a += c.area;
            for d in 0..2 {
                cs[d] += c.area * v.s[d];
                cm[d] += c.area * v.m[d];
            }
        }
        let (cs, cm) = ([cs[0] / a, cs[1] / a], [cm[0] / a, cm[1] / a]);
        let (x, _) = tri::map(xs, cs);
        let km = mesh.face(self.grid.faces()[i]).len();
        let own = norm(sub(x, self.project(i, km, x, cm).x));
        match self.grid.closest(mesh, x) {
            Some(best) => own > best.distance + HIDDEN_FRACTION * self.diameter[i],
            None => false,
        }
    }
}
