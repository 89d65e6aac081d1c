//! Closest-point projection onto (curved) boundary faces, and a bucket grid
//! to find the candidate master faces of a point or of a slave face.
//!
//! Geometry is fixed (small strain): projections are computed once in the
//! reference configuration.
//!
//! The closest point x_m = x(ξ*) of a face to a point p solves the
//! orthogonality conditions (x(ξ) − p)·∂x/∂ξ_α = 0 (α = 1, 2), here by
//! Gauss-Newton: exact in one step on a flat face (an affine map), and
//! quadratically convergent on a curved TRI6 face. Unless asked otherwise
//! the iterate is clamped into the triangle, so that the result is the
//! closest point of the face itself (on an edge when p lies beyond it).

use std::collections::HashMap;

use crate::element::tri;
use crate::mesh::Mesh;
use crate::vec3::{dot, sub};

/// Result of projecting a point onto one face of a mesh.
#[derive(Copy, Clone, Debug)]
pub struct Projection {
    /// Face index.
    pub face: usize,
    /// Reference coordinates of the closest point on the face.
    pub xi: [f64; 2],
    /// The closest point, m.
    pub x: [f64; 3],
    /// Unit normal of the face there (right-hand normal of its node order).
    pub normal: [f64; 3],
    /// Distance from the projected point, m.
    pub distance: f64,
    /// True if the closest point is inside the face (not clamped to its edge).
    pub inside: bool,
}

/// The projection of a point onto a face given by its nodal coordinates.
#[derive(Copy, Clone, Debug)]
pub struct OnFace {
    /// Reference coordinates of the projected point.
    pub xi: [f64; 2],
    /// The projected point x(ξ), m.
    pub x: [f64; 3],
    /// Unit right-hand normal of the node order at ξ.
    pub normal: [f64; 3],
    /// True if ξ lies in the triangle (within 1e-9 in reference coordinates).
    pub inside: bool,
}

/// Tolerance on reference coordinates for "inside the triangle": round-off
/// of the Gauss-Newton iterate (|ξ| ≤ 1), far below any element's size.
const INSIDE_TOL: f64 = 1e-9;

/// Gauss-Newton iterations: a flat face needs one, a curved TRI6 face of a
/// gmsh mesh (deviation from flat ≪ its size) five or six to round-off.
const MAX_ITERATIONS: usize = 25;

/// Convergence of the Gauss-Newton step, in reference coordinates: round-off.
const STEP_TOL: f64 = 1e-13;

/// Tangents ∂x/∂ξ, ∂x/∂η and position at `xi` of a face with nodes `x`.
fn tangents(x: &[[f64; 3]], xi: [f64; 2]) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let k = x.len();
    let mut n = [0.0; 6];
    let mut dn = [[0.0; 2]; 6];
    tri::shape(xi, &mut n[..k]);
    tri::grad(xi, &mut dn[..k]);
    let mut p = [0.0; 3];
    let mut t1 = [0.0; 3];
    let mut t2 = [0.0; 3];
    for a in 0..k {
        for d in 0..3 {
            p[d] += n[a] * x[a][d];
            t1[d] += dn[a][0] * x[a][d];
            t2[d] += dn[a][1] * x[a][d];
        }
    }
    (p, t1, t2)
}

/// Unit right-hand normal at `xi` of a face with nodes `x` (3 or 6, m).
pub fn face_normal(x: &[[f64; 3]], xi: [f64; 2]) -> [f64; 3] {
    let (_, t1, t2) = tangents(x, xi);
    let n = tri::cross(t1, t2);
    let len = dot(n, n).sqrt();
    [n[0] / len, n[1] / len, n[2] / len]
}

fn is_inside(xi: [f64; 2]) -> bool {
    xi[0] >= -INSIDE_TOL && xi[1] >= -INSIDE_TOL && xi[0] + xi[1] <= 1.0 + INSIDE_TOL
}

/// Clamps reference coordinates into the triangle.
fn clamp(xi: [f64; 2]) -> [f64; 2] {
    let mut a = xi[0].max(0.0);
    let mut b = xi[1].max(0.0);
    let s = a + b;
    if s > 1.0 {
        a /= s;
        b /= s;
    }
    [a, b]
}

/// Closest point on face `x` (3 or 6 nodes, m) to `p`, by Gauss-Newton on
/// (x(ξ) − p)·t_α = 0 from the centroid, clamped to the triangle.
pub fn project_on_face(x: &[[f64; 3]], p: [f64; 3]) -> OnFace {
    project_on_face_from(x, p, [1.0 / 3.0, 1.0 / 3.0], true)
}

/// As [`project_on_face`], from the start `xi0`; with `clamped` false the
/// iterate is not clamped, so that a point slightly beyond an edge projects
/// onto the face's smooth extension (the map x(ξ) continued outside the
/// triangle), as the segmented mortar integration needs at the edges of
/// its integration cells.
pub fn project_on_face_from(x: &[[f64; 3]], p: [f64; 3], xi0: [f64; 2], clamped: bool) -> OnFace {
    let mut xi = if clamped { clamp(xi0) } else { xi0 };
    let mut inside = is_inside(xi);
    for _ in 0..MAX_ITERATIONS {
        let (q, t1, t2) = tangents(x, xi);
        let r = sub(q, p);
        // Normal equations of the linearised problem.
        let (a11, a12, a22) = (dot(t1, t1), dot(t1, t2), dot(t2, t2));
        let (b1, b2) = (-dot(r, t1), -dot(r, t2));
        let det = a11 * a22 - a12 * a12;
        if !(det > 0.0) {
            break;
        }
        let d = [(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det];
        let next = [xi[0] + d[0], xi[1] + d[1]];
        inside = is_inside(next);
        let c = if clamped { clamp(next) } else { next };
        let step = (c[0] - xi[0]).abs() + (c[1] - xi[1]).abs();
        xi = c;
        if step < STEP_TOL {
            break;
        }
    }
    let (q, t1, t2) = tangents(x, xi);
    let n = tri::cross(t1, t2);
    let len = dot(n, n).sqrt();
    OnFace {
        xi,
        x: q,
        normal: [n[0] / len, n[1] / len, n[2] / len],
        inside,
    }
}

/// Candidate search over a set of faces: a uniform grid of buckets of the
/// faces' bounding boxes.
pub struct FaceGrid {
    faces: Vec<usize>,
    /// Per face: a box holding all of it ([`hull_box`]), m.
    hulls: Vec<([f64; 3], [f64; 3])>,
    lo: [f64; 3],
    cell: f64,
    buckets: HashMap<[i64; 3], Vec<u32>>,
    /// Largest face diameter, m.
    pub max_diameter: f64,
}

/// A box holding the whole face with nodes `x` (3 or 6, m): the box of
/// its Bézier control points. A TRI6 face can bulge beyond the box of its
/// nodes (an edge through 0, 1, 1 at t = 0, ½, 1 reaches 9/8 at t = ¾),
/// but the quadratic map is the Bézier form with control points at the
/// corners and, per edge (a, b) with mid-node m, at 2 x_m − (x_a + x_b)/2,
/// and a Bézier triangle lies in the convex hull of its control points.
fn hull_box(x: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut grow = |p: [f64; 3]| {
        for d in 0..3 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    };
    for &p in &x[..3] {
        grow(p);
    }
    if x.len() == 6 {
        for (k, [a, b]) in tri::EDGES.iter().enumerate() {
            grow(std::array::from_fn(|d| {
                2.0 * x[3 + k][d] - 0.5 * (x[*a][d] + x[*b][d])
            }));
        }
    }
    (lo, hi)
}

/// Distance from `p` to the box [lo, hi], m: at most the distance to any
/// point in it.
fn box_distance(p: [f64; 3], (lo, hi): ([f64; 3], [f64; 3])) -> f64 {
    let v: [f64; 3] = std::array::from_fn(|d| (lo[d] - p[d]).max(p[d] - hi[d]).max(0.0));
    dot(v, v).sqrt()
}

/// Nodal coordinates of face `f` (the first `mesh.face(f).len()` are set), m.
pub fn face_coords(mesh: &Mesh, f: usize) -> [[f64; 3]; 6] {
    let mut x = [[0.0; 3]; 6];
    for (a, &n) in mesh.face(f).iter().enumerate() {
        x[a] = mesh.nodes[n];
    }
    x
}

impl FaceGrid {
    /// Grid over `faces` of `mesh`, buckets of the largest face diameter.
    pub fn new(mesh: &Mesh, faces: &[usize]) -> Self {
        let mut max_d: f64 = 0.0;
        let mut lo = [f64::INFINITY; 3];
        for &f in faces {
            let nodes = mesh.face(f);
            for &a in nodes {
                for d in 0..3 {
                    lo[d] = lo[d].min(mesh.nodes[a][d]);
                }
                for &b in nodes {
                    let v = sub(mesh.nodes[a], mesh.nodes[b]);
                    max_d = max_d.max(dot(v, v).sqrt());
                }
            }
        }
        let cell = max_d.max(f64::MIN_POSITIVE);
        let hulls = faces
            .iter()
            .map(|&f| hull_box(&face_coords(mesh, f)[..mesh.face(f).len()]))
            .collect();
        let mut grid = FaceGrid {
            faces: faces.to_vec(),
            hulls,
            lo,
            cell,
            buckets: HashMap::new(),
            max_diameter: max_d,
        };
        for (i, &f) in faces.iter().enumerate() {
            let (blo, bhi) = bounds(mesh, mesh.face(f));
            let (c0, c1) = (grid.bucket(blo), grid.bucket(bhi));
            for ix in c0[0]..=c1[0] {
                for iy in c0[1]..=c1[1] {
                    for iz in c0[2]..=c1[2] {
                        grid.buckets.entry([ix, iy, iz]).or_default().push(i as u32);
                    }
                }
            }
        }
        grid
    }

    /// The faces of the grid, in the order of the indices [`FaceGrid::near`] returns.
    pub fn faces(&self) -> &[usize] {
        &self.faces
    }

    fn bucket(&self, p: [f64; 3]) -> [i64; 3] {
        std::array::from_fn(|d| ((p[d] - self.lo[d]) / self.cell).floor() as i64)
    }

    /// Indices into [`FaceGrid::faces`] (ascending, unique) of the faces in
    /// the buckets of the box [lo, hi] (m) and the buckets next to them: at
    /// least every face within one bucket size (the largest face diameter)
    /// of the box.
    pub fn near(&self, lo: [f64; 3], hi: [f64; 3]) -> Vec<u32> {
        let (c0, c1) = (self.bucket(lo), self.bucket(hi));
        let mut seen: Vec<u32> = Vec::new();
        for ix in c0[0] - 1..=c1[0] + 1 {
            for iy in c0[1] - 1..=c1[1] + 1 {
                for iz in c0[2] - 1..=c1[2] + 1 {
                    if let Some(list) = self.buckets.get(&[ix, iy, iz]) {
                        seen.extend_from_slice(list);
                    }
                }
            }
        }
        seen.sort_unstable();
        seen.dedup();
        seen
    }

    /// The closest projection of `p` onto the faces within one bucket of it
    /// (so at least within the largest face diameter). None if no face is near.
    ///
    /// Faces within round-off of the smallest distance (1e-9 of a bucket)
    /// tie: the first one inside its face wins, else the first one, in the
    /// order of [`FaceGrid::faces`]. A face is projected only if its hull
    /// box ([`hull_box`]) is within the smallest distance so far (plus the
    /// tie margin), nearest boxes first: on a graded surface a bucket of the
    /// largest face's size holds hundreds of small faces, and a projection
    /// costs a few Gauss-Newton steps, while a box distance costs six
    /// comparisons. The boxes hold the faces, so a face left out is farther
    /// than the winner by more than the tie margin and could not have won:
    /// the answer is that of projecting onto every face in the buckets with
    /// this rule. The sequential fold it replaced (each face against the
    /// best so far) agrees with it except where three or more faces form a
    /// chain of ties longer than the margin; on the suite's meshes it gave
    /// the same face and bits at every test point (the tests below).
    pub fn closest(&self, mesh: &Mesh, p: [f64; 3]) -> Option<Projection> {
        let tie = 1e-9 * self.cell;
        let mut near: Vec<(f64, u32)> = self
            .near(p, p)
            .into_iter()
            .map(|i| (box_distance(p, self.hulls[i as usize]), i))
            .collect();
        near.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut best = f64::INFINITY;
        let mut found: Vec<(u32, Projection)> = Vec::new();
        for &(bound, i) in &near {
            if bound > best + tie {
                break;
            }
            let f = self.faces[i as usize];
            let x = face_coords(mesh, f);
            let on = project_on_face(&x[..mesh.face(f).len()], p);
            let v = sub(p, on.x);
            let distance = dot(v, v).sqrt();
            best = best.min(distance);
            found.push((
                i,
                Projection {
                    face: f,
                    xi: on.xi,
                    x: on.x,
                    normal: on.normal,
                    distance,
                    inside: on.inside,
                },
            ));
        }
        found.retain(|(_, c)| c.distance <= best + tie);
        found.sort_unstable_by_key(|(i, _)| *i);
        let first_inside = found.iter().find(|(_, c)| c.inside);
        first_inside.or(found.first()).map(|(_, c)| *c)
    }
}

/// Bounding box of the nodes `nodes` of `mesh`, m.
pub fn bounds(mesh: &Mesh, nodes: &[usize]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &a in nodes {
        for d in 0..3 {
            lo[d] = lo[d].min(mesh.nodes[a][d]);
            hi[d] = hi[d].max(mesh.nodes[a][d]);
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Goal: [`hull_box`] holds the whole of a curved TRI6 face, where the
    /// box of its nodes does not. The face bulges: its mid-edge nodes sit
    /// off the corners' plane and off the edges' midpoints, so the map
    /// overshoots the nodes. Exact containment is expected up to the
    /// round-off of evaluating the map (1e-15 of the face's size).
    #[test]
    fn hull_box_holds_the_curved_face() {
        let x = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.5, -0.2, 0.3],
            [0.7, 0.7, 0.3],
            [-0.2, 0.5, 0.3],
        ];
        let (lo, hi) = hull_box(&x);
        let (nlo, nhi) = hull_box(&x[..3]);
        let nodes_hi = x
            .iter()
            .fold(nhi, |h, p| std::array::from_fn(|d| h[d].max(p[d])));
        let nodes_lo = x
            .iter()
            .fold(nlo, |l, p| std::array::from_fn(|d| l[d].min(p[d])));
        let mut beyond_nodes = false;
        let steps = 40;
        for i in 0..=steps {
            for j in 0..=steps - i {
                let xi = [i as f64 / steps as f64, j as f64 / steps as f64];
                let (p, _, _) = tangents(&x, xi);
                for d in 0..3 {
                    assert!(
                        p[d] >= lo[d] - 1e-15 && p[d] <= hi[d] + 1e-15,
                        "{p:?} at {xi:?}"
                    );
                    beyond_nodes |= p[d] > nodes_hi[d] || p[d] < nodes_lo[d];
                }
            }
        }
        assert!(beyond_nodes, "the face must bulge beyond its nodes' box");
    }

    /// The closest projection as it was before the hull boxes: every face
    /// in the buckets projected, in order, the smaller distance winning and,
    /// within 1e-9 of a bucket, a face inside beating a clamped one.
    fn closest_by_every_face(grid: &FaceGrid, mesh: &Mesh, p: [f64; 3]) -> Option<Projection> {
        let mut best: Option<Projection> = None;
        for i in grid.near(p, p) {
            let f = grid.faces[i as usize];
            let x = face_coords(mesh, f);
            let on = project_on_face(&x[..mesh.face(f).len()], p);
            let v = sub(p, on.x);
            let cand = Projection {
                face: f,
                xi: on.xi,
                x: on.x,
                normal: on.normal,
                distance: dot(v, v).sqrt(),
                inside: on.inside,
            };
            best = match best {
                None => Some(cand),
                Some(b) => {
                    let tie = (cand.distance - b.distance).abs() <= 1e-9 * grid.cell;
                    let better = if tie {
                        cand.inside && !b.inside
                    } else {
                        cand.distance < b.distance
                    };
                    Some(if better { cand } else { b })
                }
            };
        }
        best
    }

    /// Goal: the pruned search of [`FaceGrid::closest`] gives exactly the
    /// answer of projecting onto every face in the buckets, on a graded
    /// TET10 contact surface (the suite's small pair-quarter mesh), for the
    /// nodes of the other body's contact surface (on it or across the gap,
    /// many of them over shared edges and corners, where faces tie) and
    /// for points off the surface on both sides. Same face, same bits.
    #[test]
    fn closest_equals_projecting_onto_every_face() {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../meshes/pair_quarter_small_tet10.msh");
        let mesh = crate::io::gmsh::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let master = &mesh
            .group("contact_a", crate::mesh::GroupDim::Surface)
            .unwrap()
            .members;
        let grid = FaceGrid::new(&mesh, master);
        let mut points: Vec<[f64; 3]> = Vec::new();
        for name in ["contact_b", "contact_a"] {
            for n in mesh.surface_nodes(name).unwrap() {
                let x = mesh.nodes[n];
                points.push(x);
                for s in [-0.3, 0.3] {
                    let h = s * grid.max_diameter;
                    points.push([x[0] + h, x[1] + 0.5 * h, x[2] - 0.25 * h]);
                }
            }
        }
        let (mut candidates, mut ties) = (0, 0);
        for &q in &points {
            // Points where two or more faces lie within the tie margin of
            // the closest (shared edges and corners): the rule's other branch.
            let d: Vec<f64> = grid
                .near(q, q)
                .into_iter()
                .map(|i| {
                    let f = grid.faces[i as usize];
                    let x = face_coords(&mesh, f);
                    let on = project_on_face(&x[..mesh.face(f).len()], q);
                    let v = sub(q, on.x);
                    dot(v, v).sqrt()
                })
                .collect();
            let min = d.iter().copied().fold(f64::INFINITY, f64::min);
            ties += (d.iter().filter(|&&x| x <= min + 1e-9 * grid.cell).count() > 1) as usize;
            let (a, b) = (
                grid.closest(&mesh, q),
                closest_by_every_face(&grid, &mesh, q),
            );
            match (a, b) {
                (Some(a), Some(b)) => {
                    assert_eq!((a.face, a.inside), (b.face, b.inside), "at {q:?}");
                    assert_eq!(a.distance.to_bits(), b.distance.to_bits(), "at {q:?}");
                    assert_eq!(a.xi.map(f64::to_bits), b.xi.map(f64::to_bits), "at {q:?}");
                }
                (None, None) => {}
                _ => panic!("at {q:?}: {a:?} against {b:?}"),
            }
            candidates += grid.near(q, q).len();
        }
        assert!(
            points.len() > 100 && candidates > 10 * points.len() && ties > 10,
            "too few points, faces or ties: {} points, {candidates} candidates, {ties} ties",
            points.len()
        );
    }
}
