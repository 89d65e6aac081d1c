//! Nested dissection on the corner graph of a quadratic mesh.
//!
//! A TET10 mesh has about seven nodes per corner node, and its node graph
//! about 40 neighbours per node, so METIS on the node graph is most of the
//! analysis (0.40 s of 0.50 s on the 84k-DOF level of `latchfem fig9`).
//! The corner graph (the corner nodes, adjacent when they share a cell)
//! is the graph of the TET4 mesh on the same corners: about 7× fewer
//! vertices and 3× fewer neighbours each.
//!
//! METIS orders the corner graph, and every mid-edge node is then placed
//! just before the *earlier* of its two corners. That keeps each
//! separator of the corner graph a separator of the node graph: a mid-edge
//! node on the edge (a, s), with a inside a part and s on the separator,
//! touches only nodes of the cells around that edge, which lie in a's part
//! or on the separator, so it is eliminated with a's part, and only the
//! mid-edge nodes of separator edges join the separator. (Placing it with
//! the later corner puts every edge that leaves a separator on it:
//! measured, 8.7× the operations on that level.)
//!
//! Measured on 2026-12-23 (AMD host): on the four levels of the 0.1%
//! `latchfem fig9` path the ordering is 5-7× faster (0.48 s against
//! 0.07 s at 84k DOFs) and the factor's operations change by −7% to +8%
//! (s = 2: 0.93×, 1.41: 1.08×, 1: 1.06×, 0.71: 0.96×); on the bench's
//! 200k-DOF box (`latchfem bench` prints the comparison) 8.2-9.0× faster
//! (0.83 s saved) for 1.02× the operations, and its factorisation took
//! 0.99-1.09× the node ordering's time in four runs (median 1.03×): there
//! the two about cancel.
//!
//! A node whose corners are both absent (fully held, or ordered last) is
//! a vertex of the corner graph itself, so every ordering is complete.

use crate::error::{FemError, Result};

use super::ordering::{metis_order, postorder, NodeGraph};

/// Checks that `corners` numbers every node of `node_of` and that every
/// pair names nodes it numbers.
pub(crate) fn check(node_of: &[usize], corners: &[[usize; 2]]) -> Result<()> {
    let n = corners.len();
    let bad_node = node_of.iter().find(|&&nd| nd >= n);
    let bad_pair = corners.iter().position(|p| p[0] >= n || p[1] >= n);
    if bad_node.is_none() && bad_pair.is_none() {
        return Ok(());
    }
    Err(FemError::InvalidParameter {
        name: "AnalysisOptions::corners".into(),
        value: match (bad_node, bad_pair) {
            (Some(nd), _) => format!("{n} pairs, but an equation of node {nd}"),
            (None, Some(k)) => format!("pair {k} = {:?} of {n}", corners[k]),
            (None, None) => unreachable!(),
        },
        expected: "one corner pair per node of the mesh, naming its nodes".into(),
    })
}

impl NodeGraph {
    /// METIS on the corner graph of the graph without `tail` (compact
    /// ids), each other node just before the earlier of its corners,
    /// postordered, then `tail`: the node permutation, `perm[new] = old`.
    /// `corners` is indexed by the nodes of `node_of` ([`check`]ed): a
    /// corner's own index twice, a mid-edge node's two corners.
    pub(crate) fn order_on_corners(
        &self,
        tail: &[usize],
        node_of: &[usize],
        corners: &[[usize; 2]],
    ) -> Result<Vec<usize>> {
        check(node_of, corners)?;
        let (xadj, flat, ids) = self.without(tail);
        let ng = ids.len();
        let node = |g: usize| node_of[self.first_eq[ids[g]]];
        let is_corner = |nd: usize| corners[nd] == [nd, nd];
        // Graph vertex of every mesh node (MAX: no equation, or in the tail).
        let mut vertex_of_node = vec![usize::MAX; corners.len()];
        for g in 0..ng {
            vertex_of_node[node(g)] = g;
        }
        // The corner graph's vertices: corners, and nodes with neither
        // corner in the graph; every other node keeps its corners there.
        let mut coarse_id = vec![usize::MAX; ng];
        let mut coarse = Vec::new();
        let mut parents: Vec<[usize; 2]> = vec![[usize::MAX; 2]; ng];
        for g in 0..ng {
            let nd = node(g);
            if !is_corner(nd) {
                let p = corners[nd].map(|c| match vertex_of_node[c] {
                    v if v != usize::MAX && is_corner(c) => v,
                    _ => usize::MAX,
                });
                if p != [usize::MAX; 2] {
                    parents[g] = p;
                    continue;
                }
            }
            coarse_id[g] = coarse.len();
            coarse.push(g);
        }
        let mut cx = vec![0usize];
        let mut ca = Vec::new();
        for &g in &coarse {
            let row = &flat[xadj[g]..xadj[g + 1]];
            ca.extend(
                row.iter()
                    .map(|&v| coarse_id[v])
                    .filter(|&c| c != usize::MAX),
            );
            cx.push(ca.len());
        }
        let cperm = metis_order(&cx, &ca)?;
        let mut pos = vec![usize::MAX; ng];
        for (k, &c) in cperm.iter().enumerate() {
            pos[coarse[c]] = k;
        }
        let mut before: Vec<Vec<usize>> = vec![Vec::new(); cperm.len()];
        for g in (0..ng).filter(|&g| coarse_id[g] == usize::MAX) {
            let k = parents[g]
                .iter()
                .filter(|&&v| v != usize::MAX)
                .map(|&v| pos[v])
                .min()
                .expect("a node outside the corner graph has a corner in it");
            before[k].push(g);
        }
        let mut graph_perm = Vec::with_capacity(ng);
        for (k, &c) in cperm.iter().enumerate() {
            graph_perm.extend_from_slice(&before[k]);
            graph_perm.push(coarse[c]);
        }
        let graph_perm = postorder(&xadj, &flat, &graph_perm);
        let mut node_perm: Vec<usize> = graph_perm.into_iter().map(|g| ids[g]).collect();
        node_perm.extend_from_slice(tail);
        Ok(node_perm)
    }
}

#[cfg(test)]
mod tests {
    use super::super::ordering::node_metis_perm;
    use super::super::{AnalysisOptions, SparseCholesky, UpperCsc};
    use crate::assembly::Assembler;
    use crate::bc::Constraints;
    use crate::mesh::CellKind;
    use crate::{generate, Material, Mesh};

    /// A clamped TET10 box (5×3×4 hexahedra, so the parts are not
    /// symmetric) and its assembler.
    fn box_mesh() -> (Mesh, Assembler) {
        let mesh = generate::box_mesh([5, 3, 4], [1.0, 0.6, 0.8], CellKind::Tet10);
        let asm = Assembler::new(&mesh, &[]);
        (mesh, asm)
    }

    /// The upper pattern of every DOF of `asm` (3 per node) and the node
    /// of every equation.
    fn upper(asm: &Assembler) -> (UpperCsc, Vec<usize>) {
        let p = &asm.pattern;
        let nn = p.row_ptr.len() - 1;
        let (mut col_ptr, mut row_idx) = (vec![0], Vec::new());
        for s in 0..3 * nn {
            for q in p.row_ptr[s / 3]..p.row_ptr[s / 3 + 1] {
                let i = p.cols[q] as usize;
                row_idx.extend((3 * i..3 * i + 3).filter(|&r| r <= s));
            }
            col_ptr.push(row_idx.len());
        }
        let n = 3 * nn;
        let pattern = UpperCsc {
            n,
            col_ptr,
            row_idx,
        };
        (pattern, (0..n).map(|e| e / 3).collect())
    }

    /// Goal: the corner-graph ordering is a complete ordering of the
    /// equations (each node's three together), with the nodes asked last
    /// last in their order, and every other mid-edge node before both of
    /// its corners (placed before the earlier one, and the postorder keeps
    /// a node before its neighbours eliminated after it).
    #[test]
    fn mid_edge_nodes_precede_their_corners() {
        let (mesh, asm) = box_mesh();
        let corners = crate::element::corner_pairs(&mesh).unwrap();
        let (pat, node_of) = upper(&asm);
        let last = mesh.surface_nodes("ymax").unwrap();
        let perm = node_metis_perm(&pat, &node_of, &last, Some(&corners)).unwrap();
        let mut sorted = perm.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..pat.n).collect::<Vec<_>>());
        let nodes: Vec<usize> = perm.chunks(3).map(|c| c[0] / 3).collect();
        for c in perm.chunks(3) {
            assert_eq!(c, [c[0], c[0] + 1, c[0] + 2], "a node's equations together");
        }
        assert_eq!(nodes[nodes.len() - last.len()..], last[..]);
        let mut pos = vec![0usize; mesh.n_nodes()];
        for (k, &nd) in nodes.iter().enumerate() {
            pos[nd] = k;
        }
        let rest = nodes.len() - last.len();
        let mut checked = 0;
        for (nd, &[a, b]) in corners.iter().enumerate() {
            if a == nd || pos[nd] >= rest {
                continue;
            }
            for c in [a, b].into_iter().filter(|&c| pos[c] < rest) {
                assert!(pos[nd] < pos[c], "mid-edge node {nd} after its corner {c}");
                checked += 1;
            }
        }
        assert!(checked > mesh.n_nodes(), "{checked} pairs checked");
    }

    /// Goal: a system ordered on the corner graph has the solution of the
    /// node-graph ordering, and about its operation count. Tolerance
    /// 1e-10 relative: both are backward-stable Cholesky factorisations of
    /// one matrix, which differ by the order of the sums, so their
    /// solutions differ by about κ·ε (κ of this clamped box near 1e4:
    /// measured 5.6e-14). The operations: measured 0.93-1.08× on the
    /// `latchfem fig9` levels and 1.02× on the bench box, but 1.17× on
    /// this small box (at most 120 corners); 1.25
    /// fails a worse placement (each mid-edge node with its later corner:
    /// 4.8× on this box, checked by that change; 8.7× on a `fig9` level).
    #[test]
    fn corner_ordering_solves_like_the_node_ordering() {
        let (mesh, asm) = box_mesh();
        let mat = Material::isotropic(169e9, 0.22).unwrap();
        let k = asm.stiffness(&mesh, &mat).unwrap();
        let mut cons = Constraints::new(3 * mesh.n_nodes());
        cons.fix_nodes(&mesh.surface_nodes("xmin").unwrap(), [true; 3], [0.0; 3]);
        let mut f = vec![0.0; 3 * mesh.n_nodes()];
        crate::surface::add_total_force(&mesh, "xmax", [0.0, -1.0, 0.3], &mut f).unwrap();
        let solve = |corners: Option<Vec<[usize; 2]>>| {
            let opts = AnalysisOptions {
                corners,
                ..Default::default()
            };
            let mut sys =
                crate::system::ReducedSystem::new(&asm.pattern, &cons, &mesh.node_tags, &opts)
                    .unwrap();
            sys.factorize(sys.reduced_values(&k)).unwrap();
            let sol = sys.solve(&asm.pattern, &k, &cons, &f).unwrap();
            (sol.u, sys.stats().flops)
        };
        let (u_nodes, flops_nodes) = solve(None);
        let (u_corners, flops_corners) = solve(crate::element::corner_pairs(&mesh));
        let d: f64 = u_nodes
            .iter()
            .zip(&u_corners)
            .map(|(a, b)| (a - b).powi(2))
            .sum();
        let s: f64 = u_nodes.iter().map(|a| a * a).sum();
        let rel = (d / s).sqrt();
        assert!(rel < 1e-10, "solutions differ by {rel:e}");
        let ratio = flops_corners / flops_nodes;
        assert!(ratio < 1.25, "corner ordering {ratio:.3}x the operations");
    }

    /// Goal: corner pairs that do not fit the equations are refused with
    /// the option named, before METIS runs.
    #[test]
    fn corner_pairs_of_another_mesh_are_refused() {
        let (mesh, asm) = box_mesh();
        let (pat, node_of) = upper(&asm);
        let mut short = crate::element::corner_pairs(&mesh).unwrap();
        short.truncate(10);
        let opts = AnalysisOptions {
            corners: Some(short),
            ..Default::default()
        };
        let e = SparseCholesky::analyse(pat, &node_of, &opts).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("AnalysisOptions::corners"), "{msg}");
    }
}
