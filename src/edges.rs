//! The edges of the cell chain and its vertices, numbered once for contact
//! checks and relaxations alike: basal vertex i is vertex 2 i and apical vertex i
//! is 2 i + 1, so vertex k's two coordinates are the dofs 2 k and 2 k + 1 of the
//! tissue's `[bx, by, ax, ay]` per lateral edge. Vertices joined by edges of zero
//! length (a triangular cell's vanished edge) are one point: [`Merged`] groups
//! them.

use crate::tissue::Tissue;
use serde::Serialize;

/// Which edge of the chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Edge {
    /// Apical edge i: a_i to a_{i+1}.
    Apical(usize),
    /// Basal edge i: b_i to b_{i+1}.
    Basal(usize),
    /// Lateral edge i: b_i to a_i.
    Lateral(usize),
}

impl std::fmt::Display for Edge {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Edge::Apical(i) => write!(f, "apical edge {i}"),
            Edge::Basal(i) => write!(f, "basal edge {i}"),
            Edge::Lateral(i) => write!(f, "lateral edge {i}"),
        }
    }
}

impl Edge {
    /// Its two vertices in a chain of n cells (across the periodic seam for edge
    /// n - 1), the second the one a collapse moves onto the first.
    pub fn vertices(self, n: usize) -> [usize; 2] {
        match self {
            Edge::Apical(i) => [2 * i + 1, 2 * ((i + 1) % n) + 1],
            Edge::Basal(i) => [2 * i, 2 * ((i + 1) % n)],
            Edge::Lateral(i) => [2 * i, 2 * i + 1],
        }
    }

    /// The first dof (x) of each of its vertices.
    pub fn dofs(self, n: usize) -> [usize; 2] {
        self.vertices(n).map(|v| 2 * v)
    }

    /// Whether it joins two neighbouring lateral edges (apical or basal): its
    /// second vertex sits one lattice step on.
    pub fn is_along(self) -> bool {
        !matches!(self, Edge::Lateral(_))
    }
}

/// Every edge of a tissue with its length, in the order apical, basal, lateral
/// of each lateral edge i.
pub fn with_lengths(t: &Tissue) -> impl Iterator<Item = (Edge, f64)> {
    let (la, lb, ll) = (t.apical_lengths(), t.basal_lengths(), t.lateral_lengths());
    (0..t.n_cells()).flat_map(move |i| {
        [
            (Edge::Apical(i), la[i]),
            (Edge::Basal(i), lb[i]),
            (Edge::Lateral(i), ll[i]),
        ]
    })
}

/// The vertices of a chain of n cells grouped by the edges that merge them (a
/// union-find: each group's representative is its lowest vertex).
#[derive(Debug, Clone)]
pub struct Merged {
    rep: Vec<usize>,
}

impl Merged {
    /// The groups of the 2 n vertices joined by `edges`.
    pub fn new(n: usize, edges: impl IntoIterator<Item = Edge>) -> Self {
        let mut m = Merged {
            rep: (0..2 * n).collect(),
        };
        for e in edges {
            let [a, b] = e.vertices(n);
            let (ra, rb) = (m.root(a), m.root(b));
            m.rep[ra.max(rb)] = ra.min(rb);
        }
        // every vertex pointing at its root: lookups are then one step
        for v in 0..m.rep.len() {
            m.rep[v] = m.root(v);
        }
        m
    }

    fn root(&self, mut v: usize) -> usize {
        while self.rep[v] != v {
            v = self.rep[v];
        }
        v
    }

    /// The representative of vertex v's group.
    pub fn of(&self, v: usize) -> usize {
        self.rep[v]
    }

    /// The vertices of v's group, ascending.
    pub fn group(&self, v: usize) -> Vec<usize> {
        let r = self.rep[v];
        (0..self.rep.len()).filter(|&k| self.rep[k] == r).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vertices_example() {
        assert_eq!(Edge::Apical(4).vertices(5), [9, 1]);
        assert_eq!(Edge::Lateral(2).vertices(5), [4, 5]);
    }

    #[test]
    fn the_new_example() {
        let m = Merged::new(4, [Edge::Apical(0), Edge::Lateral(1)]);
        assert_eq!(m.group(1), vec![1, 2, 3]); // a_0, b_1 and a_1 are one point
        assert_eq!(m.group(0), vec![0]);
    }
}
