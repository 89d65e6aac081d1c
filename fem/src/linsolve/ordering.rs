//! Fill-reducing orderings: METIS nested dissection of the node graph, or
//! of the corner graph of a TET10 mesh ([`super::corners`], what every
//! `StaticModel` asks for), expanded to the equations of each node (the
//! default), optionally with a
//! set of nodes ordered last (their equations are then the trailing block
//! of the factor, whose Schur complement the contact solver reads), or
//! faer's approximate minimum degree.
//!
//! Measured on this project's machine kind (FACTS.md, TET10 elasticity,
//! 200k DOFs) METIS fills L 2x less than faer's AMD and factorises 4x
//! faster; `latchfem bench` re-measures it.

use crate::error::{FemError, MetisFailure, Result};

use super::UpperCsc;

/// Held around every METIS call. GKlib's random-number generator (the
/// Mersenne twister of `GKlib/random.c`, which METIS reseeds at the start
/// of each call) is a process-wide static, not per thread: two calls at
/// once race on it (a data race in C) and give orderings that change from
/// run to run. Measured: with two analyses at once (two tests), faer's
/// loop and the tree-parallel loop were handed different orderings and
/// reported different first bad pivots. Under the lock every ordering is
/// reproducible.
static METIS_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn metis_lock() -> std::sync::MutexGuard<'static, ()> {
    METIS_LOCK.lock().unwrap_or_else(|p| p.into_inner())
}

/// Fill-reducing ordering.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum Ordering {
    /// METIS nested dissection on the node graph, or on the corner graph
    /// with [`super::AnalysisOptions::corners`] (default).
    #[default]
    Metis,
    /// faer's approximate minimum degree on the DOF graph.
    Amd,
}

/// A graph in METIS's index type, without self loops.
fn metis_graph(xadj: &[usize], adj: &[usize]) -> (Vec<metis_sys::idx_t>, Vec<metis_sys::idx_t>) {
    let n = xadj.len() - 1;
    let mut x: Vec<metis_sys::idx_t> = Vec::with_capacity(n + 1);
    let mut a: Vec<metis_sys::idx_t> = Vec::with_capacity(adj.len());
    x.push(0);
    for i in 0..n {
        for &j in &adj[xadj[i]..xadj[i + 1]] {
            if j != i {
                a.push(j as metis_sys::idx_t);
            }
        }
        x.push(a.len() as metis_sys::idx_t);
    }
    (x, a)
}

fn metis_status(status: std::os::raw::c_int, n: usize) -> Result<()> {
    if status == metis_sys::rstatus_et_METIS_OK {
        return Ok(());
    }
    let reason = match status {
        metis_sys::rstatus_et_METIS_ERROR_INPUT => MetisFailure::Input,
        metis_sys::rstatus_et_METIS_ERROR_MEMORY => MetisFailure::Memory,
        other => MetisFailure::Other(other),
    };
    Err(FemError::Ordering { nodes: n, reason })
}

/// METIS's default options, numbering from 0.
fn metis_options() -> [metis_sys::idx_t; metis_sys::METIS_NOPTIONS as usize] {
    let mut options = [0 as metis_sys::idx_t; metis_sys::METIS_NOPTIONS as usize];
    // SAFETY: options is METIS_NOPTIONS long.
    unsafe {
        metis_sys::METIS_SetDefaultOptions(options.as_mut_ptr());
    }
    options[metis_sys::moptions_et_METIS_OPTION_NUMBERING as usize] = 0;
    options
}

/// METIS nested-dissection ordering of a graph given by CSR adjacency
/// (self loops allowed; they are dropped). Returns `perm` with
/// `perm[new] = old`.
pub fn metis_order(xadj: &[usize], adj: &[usize]) -> Result<Vec<usize>> {
    let n = xadj.len() - 1;
    if n == 0 {
        return Ok(Vec::new());
    }
    let (mut x, mut a) = metis_graph(xadj, adj);
    let mut nv = n as metis_sys::idx_t;
    let mut perm = vec![0 as metis_sys::idx_t; n];
    let mut iperm = vec![0 as metis_sys::idx_t; n];
    let mut options = metis_options();
    let _guard = metis_lock();
    // SAFETY: METIS reads x/a of the sizes given and writes n entries to
    // perm/iperm; options is METIS_NOPTIONS long; no other METIS call
    // runs (the lock).
    let status = unsafe {
        metis_sys::METIS_NodeND(
            &mut nv,
            x.as_mut_ptr(),
            a.as_mut_ptr(),
            std::ptr::null_mut(),
            options.as_mut_ptr(),
            perm.as_mut_ptr(),
            iperm.as_mut_ptr(),
        )
    };
    metis_status(status, n)?;
    Ok(perm.into_iter().map(|p| p as usize).collect())
}

/// Expands a node permutation to the equations of the nodes: `first_eq`
/// holds each node's first equation (and n at the end).
pub(crate) fn expand(node_perm: &[usize], first_eq: &[usize]) -> Vec<usize> {
    let mut perm = Vec::with_capacity(*first_eq.last().unwrap_or(&0));
    for &nd in node_perm {
        perm.extend(first_eq[nd]..first_eq[nd + 1]);
    }
    perm
}

/// The node graph of an equation pattern: nodes numbered compactly in
/// the order of their first equation (a node's equations are
/// consecutive), and their adjacency.
#[derive(Clone, Debug)]
pub(crate) struct NodeGraph {
    /// First equation of each compact node, and n at the end.
    pub first_eq: Vec<usize>,
    /// Symmetric adjacency (CSR, no self loops, each row increasing).
    pub xadj: Vec<usize>,
    /// Neighbours.
    pub adj: Vec<usize>,
}

impl NodeGraph {
    /// The node graph of the upper CSC `pattern`; `node_of` maps every
    /// equation to its node.
    pub(crate) fn new(pattern: &UpperCsc, node_of: &[usize]) -> Self {
        let n = pattern.n;
        assert_eq!(node_of.len(), n, "node_of must map every equation");
        let mut first_eq: Vec<usize> = Vec::new();
        let mut node_id = vec![0usize; n];
        let mut last = usize::MAX;
        for (eq, &nd) in node_of.iter().enumerate() {
            if nd != last || eq == 0 {
                first_eq.push(eq);
                last = nd;
            }
            node_id[eq] = first_eq.len() - 1;
        }
        first_eq.push(n);
        let nn = first_eq.len() - 1;
        // Lower neighbours of each node (rows of its columns lie at or
        // above them: node ids grow with the equations), each once.
        let mut mark = vec![usize::MAX; nn];
        let mut low_ptr = vec![0usize];
        let mut low = Vec::new();
        let mut degree = vec![0usize; nn];
        for b in 0..nn {
            for j in first_eq[b]..first_eq[b + 1] {
                for &i in &pattern.row_idx[pattern.col_ptr[j]..pattern.col_ptr[j + 1]] {
                    let a = node_id[i];
                    if a != b && mark[a] != b {
                        mark[a] = b;
                        low.push(a);
                        degree[a] += 1;
                        degree[b] += 1;
                    }
                }
            }
            low_ptr.push(low.len());
        }
        let mut xadj = vec![0usize; nn + 1];
        for v in 0..nn {
            xadj[v + 1] = xadj[v] + degree[v];
        }
        // METIS does not need sorted rows; sorted rows make the graph,
        // hence the ordering, independent of how the pattern was built.
        let mut fill = xadj.clone();
        let mut adj = vec![0usize; xadj[nn]];
        for b in 0..nn {
            for &a in &low[low_ptr[b]..low_ptr[b + 1]] {
                adj[fill[b]] = a;
                fill[b] += 1;
                adj[fill[a]] = b;
                fill[a] += 1;
            }
        }
        for v in 0..nn {
            adj[xadj[v]..xadj[v + 1]].sort_unstable();
        }
        NodeGraph {
            first_eq,
            xadj,
            adj,
        }
    }

    /// Number of nodes.
    pub(crate) fn n_nodes(&self) -> usize {
        self.first_eq.len() - 1
    }

    /// The compact ids of `last_nodes` (in `node_of`'s numbering; nodes
    /// without an equation are absent), each once, in the order given.
    pub(crate) fn compact(&self, node_of: &[usize], last_nodes: &[usize]) -> Vec<usize> {
        let nn = self.n_nodes();
        let mut id_of_node = std::collections::HashMap::with_capacity(nn);
        for id in 0..nn {
            id_of_node.insert(node_of[self.first_eq[id]], id);
        }
        let mut seen = vec![false; nn];
        let mut tail = Vec::with_capacity(last_nodes.len());
        for nd in last_nodes {
            if let Some(&id) = id_of_node.get(nd) {
                if !seen[id] {
                    seen[id] = true;
                    tail.push(id);
                }
            }
        }
        tail
    }

    /// The graph without the nodes `tail` (compact ids): its adjacency
    /// (CSR) and the compact id of each of its vertices.
    pub(crate) fn without(&self, tail: &[usize]) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
        let nn = self.n_nodes();
        if tail.is_empty() {
            return (self.xadj.clone(), self.adj.clone(), (0..nn).collect());
        }
        let mut graph_id = vec![usize::MAX; nn];
        for &t in tail {
            graph_id[t] = usize::MAX - 1;
        }
        let mut ids = Vec::with_capacity(nn - tail.len());
        for id in 0..nn {
            if graph_id[id] == usize::MAX {
                graph_id[id] = ids.len();
                ids.push(id);
            }
        }
        let mut xadj = vec![0usize];
        let mut flat = Vec::with_capacity(self.adj.len());
        for &id in &ids {
            let row = &self.adj[self.xadj[id]..self.xadj[id + 1]];
            flat.extend(row.iter().map(|&v| graph_id[v]).filter(|&g| g < ids.len()));
            xadj.push(flat.len());
        }
        (xadj, flat, ids)
    }

    /// METIS nested dissection of the graph without the nodes `tail`
    /// (compact ids), postordered, then `tail` in its order: the node
    /// permutation, `perm[new] = old`.
    pub(crate) fn order(&self, tail: &[usize]) -> Result<Vec<usize>> {
        let (xadj, flat, ids) = self.without(tail);
        let graph_perm = postorder(&xadj, &flat, &metis_order(&xadj, &flat)?);
        let mut node_perm: Vec<usize> = graph_perm.into_iter().map(|g| ids[g]).collect();
        node_perm.extend_from_slice(tail);
        Ok(node_perm)
    }

    /// [`Self::order`], on the corner graph when `corners` is given
    /// ([`super::corners`]; `node_of` maps equations to the nodes that
    /// `corners` numbers).
    pub(crate) fn order_in(
        &self,
        tail: &[usize],
        node_of: &[usize],
        corners: Option<&[[usize; 2]]>,
    ) -> Result<Vec<usize>> {
        match corners {
            Some(c) => self.order_on_corners(tail, node_of, c),
            None => self.order(tail),
        }
    }
}

/// METIS on the node graph of `pattern` (`node_of`: the node of each
/// equation; a node's equations are consecutive), or on its corner graph
/// with `corners` ([`super::corners`]), with the nodes of `last_nodes`
/// (in `node_of`'s numbering) taken out of the graph and ordered last, in
/// the order given. Returns `perm[new] = old` over the
/// equations.
pub fn node_metis_perm(
    pattern: &UpperCsc,
    node_of: &[usize],
    last_nodes: &[usize],
    corners: Option<&[[usize; 2]]>,
) -> Result<Vec<usize>> {
    let g = NodeGraph::new(pattern, node_of);
    let tail = g.compact(node_of, last_nodes);
    let node_perm = g.order_in(&tail, node_of, corners)?;
    Ok(expand(&node_perm, &g.first_eq))
}

/// The elimination tree of the graph (`xadj`, `adj`) eliminated in the
/// order `perm` (`perm[new] = old`): `parent[new]`, `usize::MAX` at roots
/// (Liu 1986, "A compact row storage scheme for Cholesky factors using
/// elimination trees", ACM TOMS 12:127, with path compression).
fn etree(xadj: &[usize], adj: &[usize], perm: &[usize]) -> Vec<usize> {
    let n = perm.len();
    let mut inv = vec![0usize; n];
    for (new, &old) in perm.iter().enumerate() {
        inv[old] = new;
    }
    let mut parent = vec![usize::MAX; n];
    let mut ancestor = vec![usize::MAX; n];
    for k in 0..n {
        let old = perm[k];
        for &j in &adj[xadj[old]..xadj[old + 1]] {
            let mut r = inv[j];
            if r >= k {
                continue;
            }
            while ancestor[r] != usize::MAX && ancestor[r] != k {
                let next = ancestor[r];
                ancestor[r] = k;
                r = next;
            }
            if ancestor[r] == usize::MAX {
                ancestor[r] = k;
                parent[r] = k;
            }
        }
    }
    parent
}

/// `perm` reordered into a postorder of its elimination tree (children
/// in their order in `perm`, each subtree numbered contiguously). A
/// postorder is an equivalent ordering: same elimination tree, same fill
/// and operation count (Liu 1990, SIAM J. Matrix Anal. Appl. 11:134, §3),
/// but every subtree is a contiguous range, which the tree-parallel
/// factorisation (`tree`) needs to hand subtrees their own slice of the
/// factor. METIS's nested dissection is mostly postordered already; its
/// minimum-degree leaves are not.
pub(crate) fn postorder(xadj: &[usize], adj: &[usize], perm: &[usize]) -> Vec<usize> {
    let n = perm.len();
    let parent = etree(xadj, adj, perm);
    let mut child_ptr = vec![0usize; n + 1];
    for &p in &parent {
        if p != usize::MAX {
            child_ptr[p + 1] += 1;
        }
    }
    for k in 0..n {
        child_ptr[k + 1] += child_ptr[k];
    }
    let mut children = vec![0usize; child_ptr[n]];
    let mut fill = child_ptr.clone();
    for (k, &p) in parent.iter().enumerate() {
        if p != usize::MAX {
            children[fill[p]] = k;
            fill[p] += 1;
        }
    }
    // Iterative depth-first search: (vertex, next child position).
    let mut out = Vec::with_capacity(n);
    let mut stack: Vec<(usize, usize)> = Vec::new();
    for root in (0..n).filter(|&k| parent[k] == usize::MAX) {
        stack.push((root, child_ptr[root]));
        while let Some(&mut (v, ref mut next)) = stack.last_mut() {
            if *next < child_ptr[v + 1] {
                let c = children[*next];
                *next += 1;
                stack.push((c, child_ptr[c]));
            } else {
                out.push(perm[v]);
                stack.pop();
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Goal: the postorder is a permutation of the same vertices, every
    /// subtree of its elimination tree is a contiguous range ending at its
    /// root, and it has the same tree (an equivalent ordering: same fill).
    /// Graph: a 9×7 grid in a scrambled order, whose tree is not
    /// postordered.
    #[test]
    fn postorder_is_an_equivalent_contiguous_ordering() {
        let (nx, ny) = (9usize, 7usize);
        let n = nx * ny;
        let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
        for y in 0..ny {
            for x in 0..nx {
                let i = x + nx * y;
                if x + 1 < nx {
                    adj[i].push(i + 1);
                    adj[i + 1].push(i);
                }
                if y + 1 < ny {
                    adj[i].push(i + nx);
                    adj[i + nx].push(i);
                }
            }
        }
        let mut xadj = vec![0];
        let mut flat = Vec::new();
        for a in &adj {
            flat.extend_from_slice(a);
            xadj.push(flat.len());
        }
        let perm: Vec<usize> = (0..n).map(|k| (k * 20) % n).collect();
        let parent = etree(&xadj, &flat, &perm);
        let post = postorder(&xadj, &flat, &perm);
        let mut sorted = post.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..n).collect::<Vec<_>>());
        assert_ne!(post, perm, "the test order must not be postordered already");
        let pp = etree(&xadj, &flat, &post);
        // Same tree: the parent of each vertex is the same vertex.
        let old_parent = |perm: &[usize], par: &[usize], v: usize| {
            let k = perm.iter().position(|&o| o == v).unwrap();
            (par[k] != usize::MAX).then(|| perm[par[k]])
        };
        for v in 0..n {
            assert_eq!(old_parent(&perm, &parent, v), old_parent(&post, &pp, v));
        }
        // Contiguous subtrees: sizes and first descendants.
        let mut size = vec![1usize; n];
        let mut first: Vec<usize> = (0..n).collect();
        for k in 0..n {
            if pp[k] != usize::MAX {
                assert!(pp[k] > k);
                size[pp[k]] += size[k];
                first[pp[k]] = first[pp[k]].min(first[k]);
            }
        }
        for k in 0..n {
            assert_eq!(k + 1 - first[k], size[k], "subtree of {k}");
        }
    }
}
