//! In-memory tetrahedral mesh: nodes, cells of one kind, boundary faces and
//! named physical groups.
//!
//! Coordinates are in metres. Node indices are compact and 0-based; the
//! original file tags are kept in [`Mesh::node_tags`] so that error messages
//! can name the node a user sees in gmsh.
//!
//! # Node ordering
//! Cells use the internal orderings documented in [`crate::element::tet4`] and
//! [`crate::element::tet10`] (the VTK order); boundary faces use the TRI3/TRI6
//! order of [`crate::element::tri`]. Readers map file orders to these.

use crate::error::{FemError, Result};

/// Kind of the volume cells of a mesh. A mesh holds one kind only.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum CellKind {
    /// 4-node linear tetrahedron.
    Tet4,
    /// 10-node quadratic (possibly curved) tetrahedron.
    Tet10,
}

impl CellKind {
    /// Nodes per cell.
    pub const fn nodes(self) -> usize {
        match self {
            CellKind::Tet4 => 4,
            CellKind::Tet10 => 10,
        }
    }
    /// The boundary face kind that matches this cell kind.
    pub const fn face_kind(self) -> FaceKind {
        match self {
            CellKind::Tet4 => FaceKind::Tri3,
            CellKind::Tet10 => FaceKind::Tri6,
        }
    }
    /// Human-readable name.
    pub const fn name(self) -> &'static str {
        match self {
            CellKind::Tet4 => "TET4",
            CellKind::Tet10 => "TET10",
        }
    }
}

/// Kind of the boundary faces of a mesh.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum FaceKind {
    /// 3-node linear triangle.
    Tri3,
    /// 6-node quadratic triangle.
    Tri6,
}

impl FaceKind {
    /// Nodes per face.
    pub const fn nodes(self) -> usize {
        match self {
            FaceKind::Tri3 => 3,
            FaceKind::Tri6 => 6,
        }
    }
}

/// Topological dimension of a physical group.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum GroupDim {
    /// A set of boundary faces (gmsh "Physical Surface").
    Surface,
    /// A set of cells (gmsh "Physical Volume").
    Volume,
}

/// A named physical group: indices into [`Mesh::cells`] or [`Mesh::faces`].
#[derive(Clone, Debug, PartialEq)]
pub struct PhysicalGroup {
    /// Name as given in the mesh file (gmsh `$PhysicalNames`), or `"tag:N"`
    /// if the file gives none.
    pub name: String,
    /// Physical tag in the file.
    pub tag: i32,
    /// Surface (faces) or volume (cells).
    pub dim: GroupDim,
    /// Indices of the member faces (surface) or cells (volume), ascending.
    pub members: Vec<usize>,
}

/// A tetrahedral mesh with one cell kind.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Node coordinates, m.
    pub nodes: Vec<[f64; 3]>,
    /// Original tag of every node in the file it was read from (1-based in
    /// gmsh); equal to index + 1 for generated meshes.
    pub node_tags: Vec<u64>,
    /// Kind of every cell.
    pub cell_kind: CellKind,
    /// Cell connectivity, `cell_kind.nodes()` node indices per cell, in the
    /// internal order.
    pub cells: Vec<usize>,
    /// Kind of every boundary face (always `cell_kind.face_kind()`).
    pub face_kind: FaceKind,
    /// Boundary-face connectivity, `face_kind.nodes()` node indices per face.
    pub faces: Vec<usize>,
    /// Physical groups.
    pub groups: Vec<PhysicalGroup>,
}

impl Mesh {
    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }
    /// Number of cells.
    pub fn n_cells(&self) -> usize {
        self.cells.len() / self.cell_kind.nodes()
    }
    /// Number of boundary faces.
    pub fn n_faces(&self) -> usize {
        self.faces.len() / self.face_kind.nodes()
    }
    /// Node indices of cell `c`.
    pub fn cell(&self, c: usize) -> &[usize] {
        let k = self.cell_kind.nodes();
        &self.cells[c * k..(c + 1) * k]
    }
    /// Node indices of face `f`.
    pub fn face(&self, f: usize) -> &[usize] {
        let k = self.face_kind.nodes();
        &self.faces[f * k..(f + 1) * k]
    }

    /// The physical group called `name`, of dimension `dim`.
    ///
    /// Errors with [`FemError::MissingGroup`] listing the groups that exist.
    pub fn group(&self, name: &str, dim: GroupDim) -> Result<&PhysicalGroup> {
        self.groups
            .iter()
            .find(|g| g.name == name && g.dim == dim)
            .ok_or_else(|| FemError::MissingGroup {
                name: name.to_string(),
                dim,
                available: self
                    .groups
                    .iter()
                    .filter(|g| g.dim == dim)
                    .map(|g| g.name.clone())
                    .collect(),
            })
    }

    /// Sorted, de-duplicated node indices of the faces of surface group `name`.
    pub fn surface_nodes(&self, name: &str) -> Result<Vec<usize>> {
        let g = self.group(name, GroupDim::Surface)?;
        let mut nodes: Vec<usize> = g
            .members
            .iter()
            .flat_map(|&f| self.face(f).iter().copied())
            .collect();
        nodes.sort_unstable();
        nodes.dedup();
        Ok(nodes)
    }

    /// Axis-aligned bounding box `(min, max)` of all nodes, m.
    pub fn bounding_box(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &self.nodes {
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        (lo, hi)
    }

    /// Checks the internal consistency of the arrays (lengths, index ranges,
    /// group members). Readers call it before returning a mesh; it does not
    /// check element shapes (see [`crate::element::check_cells`]).
    pub fn check_consistency(&self) -> Result<()> {
        let n = self.nodes.len();
        let bad = |what: String| Err(FemError::InvalidMesh { reason: what });
        if self.node_tags.len() != n {
            return bad(format!(
                "{} node tags for {} nodes",
                self.node_tags.len(),
                n
            ));
        }
        if self.face_kind != self.cell_kind.face_kind() {
            return bad(format!(
                "{:?} faces with {} cells",
                self.face_kind,
                self.cell_kind.name()
            ));
        }
        if self.cells.len() % self.cell_kind.nodes() != 0
            || self.faces.len() % self.face_kind.nodes() != 0
        {
            return bad("connectivity length is not a multiple of the nodes per element".into());
        }
        if self.n_cells() == 0 {
            return bad("the mesh has no volume cells".into());
        }
        if let Some(&i) = self.cells.iter().chain(&self.faces).find(|&&i| i >= n) {
            return bad(format!("node index {i} out of range (mesh has {n} nodes)"));
        }
        for p in &self.nodes {
            if p.iter().any(|x| !x.is_finite()) {
                return bad(format!("a node has a non-finite coordinate {p:?}"));
            }
        }
        for g in &self.groups {
            let len = match g.dim {
                GroupDim::Surface => self.n_faces(),
                GroupDim::Volume => self.n_cells(),
            };
            if let Some(&m) = g.members.iter().find(|&&m| m >= len) {
                return bad(format!("group '{}' refers to element {m} of {len}", g.name));
            }
        }
        Ok(())
    }
}
