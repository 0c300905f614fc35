//! Contact and degenerate cells (MODEL.md, "Contact and degenerate cells").
//!
//! A tissue is a valid planar shape when no two of its edges that share no
//! vertex touch or cross: apical with apical and basal with basal (self-contact
//! of a surface, across the periodic seam too), apical with basal (the tissue
//! folding onto itself or a cell turning into a bow tie), and lateral edges
//! (cells overlapping). Candidate pairs come from a uniform grid of the edges'
//! bounding boxes, so the check is O(N).

use crate::tissue::Tissue;
use serde::Serialize;
use std::collections::HashMap;

/// Which edges of a cell chain.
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

/// Two edges that touch or cross.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Contact {
    /// One edge.
    pub a: Edge,
    /// The other.
    pub b: Edge,
    /// Where, approximately (a point of the first edge near the second).
    pub at: [f64; 2],
}

impl std::fmt::Display for Contact {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} and {} touch or cross near ({:.4}, {:.4})",
            self.a, self.b, self.at[0], self.at[1]
        )
    }
}

type Seg = ([f64; 2], [f64; 2]);

fn orient(p: [f64; 2], q: [f64; 2], r: [f64; 2]) -> f64 {
    (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
}

fn point_seg_dist2(p: [f64; 2], s: Seg) -> f64 {
    let (a, b) = s;
    let d = [b[0] - a[0], b[1] - a[1]];
    let l2 = d[0] * d[0] + d[1] * d[1];
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let c = [a[0] + t * d[0] - p[0], a[1] + t * d[1] - p[1]];
    c[0] * c[0] + c[1] * c[1]
}

/// Whether segments s and t cross or come closer than `touch`.
fn meet(s: Seg, t: Seg, touch: f64) -> bool {
    let (d1, d2) = (orient(t.0, t.1, s.0), orient(t.0, t.1, s.1));
    let (d3, d4) = (orient(s.0, s.1, t.0), orient(s.0, s.1, t.1));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let t2 = touch * touch;
    point_seg_dist2(s.0, t) <= t2
        || point_seg_dist2(s.1, t) <= t2
        || point_seg_dist2(t.0, s) <= t2
        || point_seg_dist2(t.1, s) <= t2
}

/// The vertices of an edge, as (surface 0 basal / 1 apical, index) pairs.
fn ends(e: Edge, n: usize) -> [(u8, usize); 2] {
    match e {
        Edge::Apical(i) => [(1, i), (1, (i + 1) % n)],
        Edge::Basal(i) => [(0, i), (0, (i + 1) % n)],
        Edge::Lateral(i) => [(0, i), (1, i)],
    }
}

/// Every pair of edges that share no vertex and touch (closer than 1e-9 of the
/// mean cell width) or cross, across the periodic seam included; at most `limit`.
pub fn contacts(t: &Tissue, limit: usize) -> Vec<Contact> {
    let n = t.n_cells();
    let lx = t.box_length;
    let mut edges: Vec<(Edge, Seg)> = Vec::with_capacity(3 * n);
    for i in 0..n as isize {
        let k = i as usize;
        edges.push((Edge::Apical(k), (t.apical(i), t.apical(i + 1))));
        edges.push((Edge::Basal(k), (t.basal(i), t.basal(i + 1))));
        edges.push((Edge::Lateral(k), (t.basal(i), t.apical(i))));
    }
    // grid over one period; each edge also in the images shifted by +-Lx that reach the box
    let longest = edges
        .iter()
        .map(|(_, (a, b))| (b[0] - a[0]).abs().max((b[1] - a[1]).abs()))
        .fold(0.0f64, f64::max);
    let cell = longest.max(lx / n as f64).max(1e-12);
    let touch = 1e-9 * lx / n as f64;
    let mut grid: HashMap<(i64, i64), Vec<(usize, i8)>> = HashMap::new();
    let key = |x: f64, y: f64| ((x / cell).floor() as i64, (y / cell).floor() as i64);
    let shifted = |s: Seg, img: i8| -> Seg {
        let d = img as f64 * lx;
        ([s.0[0] + d, s.0[1]], [s.1[0] + d, s.1[1]])
    };
    for (k, (_, s)) in edges.iter().enumerate() {
        for img in [-1i8, 0, 1] {
            let s = shifted(*s, img);
            let (x0, x1) = (s.0[0].min(s.1[0]), s.0[0].max(s.1[0]));
            let (y0, y1) = (s.0[1].min(s.1[1]), s.0[1].max(s.1[1]));
            let (a, b) = (key(x0 - touch, y0 - touch), key(x1 + touch, y1 + touch));
            for gx in a.0..=b.0 {
                for gy in a.1..=b.1 {
                    grid.entry((gx, gy)).or_default().push((k, img));
                }
            }
        }
    }
    let mut found: Vec<Contact> = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut keys: Vec<&(i64, i64)> = grid.keys().collect();
    keys.sort(); // deterministic order of the report
    for g in keys {
        let list = &grid[g];
        for (u, &(i, ii)) in list.iter().enumerate() {
            for &(j, jj) in &list[u + 1..] {
                if i == j {
                    continue;
                }
                let (ea, eb) = (edges[i].0, edges[j].0);
                // image pairs that differ by a whole period are the same pair of edges
                let rel = jj - ii;
                let (lo, hi, r) = if i < j { (i, j, rel) } else { (j, i, -rel) };
                if !seen.insert((lo, hi, r)) {
                    continue;
                }
                let shares = ends(ea, n).iter().any(|v| ends(eb, n).contains(v));
                // sharing a vertex matters only for the images that actually share it
                let s = shifted(edges[i].1, ii);
                let t2 = shifted(edges[j].1, jj);
                if shares && joined(s, t2, touch) {
                    continue;
                }
                if meet(s, t2, touch) {
                    found.push(Contact {
                        a: ea,
                        b: eb,
                        // the midpoint of the first edge, brought into the box [0, Lx)
                        at: [
                            (0.5 * (s.0[0] + s.1[0])).rem_euclid(lx),
                            0.5 * (s.0[1] + s.1[1]),
                        ],
                    });
                    if found.len() >= limit {
                        return found;
                    }
                }
            }
        }
    }
    found
}

/// Whether two segments share an endpoint (as placed).
fn joined(s: Seg, t: Seg, touch: f64) -> bool {
    let same =
        |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).abs() <= touch && (p[1] - q[1]).abs() <= touch;
    same(s.0, t.0) || same(s.0, t.1) || same(s.1, t.0) || same(s.1, t.1)
}

/// Cells with an apical, basal or lateral edge shorter than `frac` of the mean cell
/// width: triangular cells, valid shapes (Haas & Goldstein 2019), reported, not refused.
pub fn triangular_cells(t: &Tissue, frac: f64) -> Vec<usize> {
    let n = t.n_cells();
    let w = t.box_length / n as f64;
    let (la, lb, ll) = (t.apical_lengths(), t.basal_lengths(), t.lateral_lengths());
    (0..n)
        .filter(|&i| la[i].min(lb[i]).min(ll[i]).min(ll[(i + 1) % n]) < frac * w)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    #[test]
    fn a_flat_and_a_buckled_tissue_have_no_contact() {
        let p = Params::new(30);
        let t = Tissue::flat(&p).unwrap().with_mode(0.5).with_noise(0.01, 3);
        assert!(contacts(&t, 10).is_empty());
    }

    #[test]
    fn a_fold_that_crosses_itself_is_found_across_the_seam() {
        let p = Params::new(12);
        let mut t = Tissue::flat(&p).unwrap();
        // push apical vertex 11 far past vertex 1 through the seam: apical edges cross
        let lx = t.box_length;
        t.dofs[4 * 11 + 2] = lx + 0.6;
        let c = contacts(&t, 10);
        assert!(!c.is_empty());
        assert!(
            c.iter().any(|c| matches!(
                (c.a, c.b),
                (Edge::Apical(_), Edge::Apical(_))
                    | (Edge::Apical(_), Edge::Lateral(_))
                    | (Edge::Lateral(_), Edge::Apical(_))
            )),
            "{c:?}"
        );
    }

    #[test]
    fn a_bow_tie_cell_is_a_contact() {
        let p = Params::new(6);
        let mut t = Tissue::flat(&p).unwrap();
        // swap the x of apical vertices 2 and 3: lateral edges 2 and 3 cross
        let (a2, a3) = (t.dofs[4 * 2 + 2], t.dofs[4 * 3 + 2]);
        t.dofs[4 * 2 + 2] = a3;
        t.dofs[4 * 3 + 2] = a2;
        let c = contacts(&t, 10);
        assert!(
            c.iter()
                .any(|c| c.a == Edge::Lateral(2) && c.b == Edge::Lateral(3)
                    || c.a == Edge::Lateral(3) && c.b == Edge::Lateral(2)),
            "{c:?}"
        );
    }
}
