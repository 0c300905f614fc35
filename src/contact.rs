//! Contact and degenerate cells (docs/model.md, "Contact and degenerate cells"):
//! what makes a shape no tissue ([`geometry_problem`]).
//!
//! A tissue is a valid planar shape when no two of its edges that share no
//! vertex touch or cross: apical with apical and basal with basal (self-contact
//! of a surface, across the periodic seam too), apical with basal (the tissue
//! folding onto itself or a cell turning into a bow tie), and lateral edges
//! (cells overlapping). Candidate pairs come from a uniform grid of the edges'
//! bounding boxes, so the check is O(N).

use crate::edges::{Edge, Merged};
use crate::geometry::{Point, orient, point_segment_distance_sq};
use crate::tissue::Tissue;
use serde::Serialize;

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

type Seg = (Point, Point);

/// Whether segments s and t cross or come closer than `touch`.
fn meet(s: Seg, t: Seg, touch: f64) -> bool {
    let (d1, d2) = (orient(t.0, t.1, s.0), orient(t.0, t.1, s.1));
    let (d3, d4) = (orient(s.0, s.1, t.0), orient(s.0, s.1, t.1));
    // orient(p, q, r) is |q - p| times r's signed distance from the line pq: a
    // segment wholly on one side of the other's line, farther than touch, is apart
    let len = |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]).hypot(b[1] - a[1]);
    let apart = |x: f64, y: f64, l: f64| x * y > 0.0 && x.abs().min(y.abs()) > touch * l;
    if apart(d1, d2, len(t.0, t.1)) || apart(d3, d4, len(s.0, s.1)) {
        return false;
    }
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let t2 = touch * touch;
    point_segment_distance_sq(s.0, t) <= t2
        || point_segment_distance_sq(s.1, t) <= t2
        || point_segment_distance_sq(t.0, s) <= t2
        || point_segment_distance_sq(t.1, s) <= t2
}

/// Every pair of edges that share no vertex and touch (closer than 1e-9 of the
/// mean cell width) or cross, across the periodic seam included; at most `limit`,
/// in a deterministic order.
///
/// Candidate pairs are those whose bounding boxes overlap: found by sorting the
/// boxes along x and sweeping (a tissue is a chain along x, so each box meets a
/// few neighbours and this is O(N log N) with a small constant), or, where the
/// tissue folds so that the sweep meets too many boxes, with a uniform grid of
/// cells about one edge long (counting sort, no hashing; O(N) for any shape).
/// Images shifted by one period enter only where they overlap the tissue's own
/// bounding box.
pub fn contacts(t: &Tissue, limit: usize) -> Vec<Contact> {
    contacts_in(&t.dofs, Some(t.box_length), limit)
}

/// [`contacts`] of a closed ring (docs/model.md, "Rings"): its vertex N is its
/// vertex 0, no periodic image; a deflated ring's surfaces touching across the
/// lumen are a contact.
pub fn ring_contacts(x: &[f64], limit: usize) -> Vec<Contact> {
    contacts_in(x, None, limit)
}

/// The contacts of the chain of lateral edges `x` ([bx, by, ax, ay] each), in a
/// periodic box of length `period`, or closed on itself (None).
fn contacts_in(x: &[f64], period: Option<f64>, limit: usize) -> Vec<Contact> {
    let n = x.len() / 4;
    let lx = period.unwrap_or(0.0);
    // vertex i of the surface at `off`, with the image shift across the seam
    let vertex = |i: usize, off: usize| -> Point {
        let k = 4 * (i % n) + off;
        let shift = if i >= n { lx } else { 0.0 };
        [x[k] + shift, x[k + 1]]
    };
    let mut base: Vec<(Edge, Seg)> = Vec::with_capacity(3 * n);
    for k in 0..n {
        base.push((Edge::Apical(k), (vertex(k, 2), vertex(k + 1, 2))));
        base.push((Edge::Basal(k), (vertex(k, 0), vertex(k + 1, 0))));
        base.push((Edge::Lateral(k), (vertex(k, 0), vertex(k, 2))));
    }
    // a cell's width: the box over N, or a ring's mean basal edge
    let width = match period {
        Some(lx) => lx / n as f64,
        None => {
            base.iter()
                .filter(|(e, _)| matches!(e, Edge::Basal(_)))
                .map(|(_, s)| (s.1[0] - s.0[0]).hypot(s.1[1] - s.0[1]))
                .sum::<f64>()
                / n as f64
        }
    };
    let touch = 1e-9 * width;
    // vertices joined by edges of zero length (a triangular cell's vanished
    // edge) are one point, and edges meeting there are adjacent
    let merged = Merged::new(
        n,
        base.iter()
            .filter(|(_, s)| (s.1[0] - s.0[0]).abs() <= touch && (s.1[1] - s.0[1]).abs() <= touch)
            .map(|(e, _)| *e),
    );
    let vertices = |e: Edge| e.vertices(n).map(|v| merged.of(v));
    let bbox = |s: &Seg| {
        [
            s.0[0].min(s.1[0]) - touch,
            s.0[0].max(s.1[0]) + touch,
            s.0[1].min(s.1[1]) - touch,
            s.0[1].max(s.1[1]) + touch,
        ]
    };
    let (mut x0, mut x1) = (f64::MAX, f64::MIN);
    for (_, s) in &base {
        let b = bbox(s);
        x0 = x0.min(b[0]);
        x1 = x1.max(b[1]);
    }
    if !(x0.is_finite() && x1.is_finite()) {
        return Vec::new();
    }
    // the placed edges, images included
    let mut placed: Vec<Placed> = Vec::with_capacity(3 * n + 16);
    let images: &[i8] = if period.is_some() { &[0, -1, 1] } else { &[0] };
    for (k, (_, s)) in base.iter().enumerate() {
        for &img in images {
            let d = img as f64 * lx;
            let seg = ([s.0[0] + d, s.0[1]], [s.1[0] + d, s.1[1]]);
            let b = bbox(&seg);
            if img == 0 || (b[1] >= x0 && b[0] <= x1) {
                placed.push(Placed {
                    base: k,
                    seg,
                    bbox: b,
                });
            }
        }
    }
    let pairs = sweep(&placed, 16 * placed.len()).unwrap_or_else(|| grid(&placed, width));
    let mut found: Vec<(usize, usize, Contact)> = Vec::new();
    for (a, b) in pairs {
        let (pa, pb) = (&placed[a as usize], &placed[b as usize]);
        if pa.base == pb.base {
            continue;
        }
        let (ba, bb) = (&pa.bbox, &pb.bbox);
        if ba[1] < bb[0] || bb[1] < ba[0] || ba[3] < bb[2] || bb[3] < ba[2] {
            continue;
        }
        let (ea, eb) = (base[pa.base].0, base[pb.base].0);
        let shares = vertices(ea).iter().any(|v| vertices(eb).contains(v));
        if shares && joined(pa.seg, pb.seg, touch) {
            continue;
        }
        if meet(pa.seg, pb.seg, touch) {
            let s = pa.seg;
            found.push((
                pa.base.min(pb.base),
                pa.base.max(pb.base),
                Contact {
                    a: ea,
                    b: eb,
                    // the midpoint of the first edge, brought into the box [0, Lx)
                    at: [
                        match period {
                            Some(lx) => (0.5 * (s.0[0] + s.1[0])).rem_euclid(lx),
                            None => 0.5 * (s.0[0] + s.1[0]),
                        },
                        0.5 * (s.0[1] + s.1[1]),
                    ],
                },
            ));
        }
    }
    // a pair across the seam may be met in two images: once is enough; the order
    // is that of the edges, whichever search found them
    found.sort_by_key(|f| (f.0, f.1));
    found.dedup_by_key(|f| (f.0, f.1));
    found.into_iter().take(limit).map(|f| f.2).collect()
}

/// An edge (or its image one period away) placed for the search, with its
/// bounding box [x0, x1, y0, y1].
struct Placed {
    base: usize,
    seg: Seg,
    bbox: [f64; 4],
}

/// Pairs of placed edges whose boxes overlap in x and y, by sorting along x and
/// sweeping; None when more than `cap` pairs overlap in x (a folded tissue).
fn sweep(placed: &[Placed], cap: usize) -> Option<Vec<(u32, u32)>> {
    let mut order: Vec<u32> = (0..placed.len() as u32).collect();
    order.sort_unstable_by(|&a, &b| {
        placed[a as usize].bbox[0]
            .total_cmp(&placed[b as usize].bbox[0])
            .then(a.cmp(&b))
    });
    let mut pairs = Vec::new();
    let mut seen = 0usize;
    for (k, &a) in order.iter().enumerate() {
        let ba = &placed[a as usize].bbox;
        for &b in &order[k + 1..] {
            let bb = &placed[b as usize].bbox;
            if bb[0] > ba[1] {
                break;
            }
            seen += 1;
            if seen > cap {
                return None;
            }
            if ba[3] >= bb[2] && bb[3] >= ba[2] {
                pairs.push((a.min(b), a.max(b)));
            }
        }
    }
    Some(pairs)
}

/// Pairs of placed edges that share a cell of a uniform grid (cells about one
/// edge long, at least `width`), each pair once: in the lowest cell both boxes cover.
fn grid(placed: &[Placed], width: f64) -> Vec<(u32, u32)> {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    let mut longest = 0.0f64;
    for p in placed {
        let b = &p.bbox;
        x0 = x0.min(b[0]);
        x1 = x1.max(b[1]);
        y0 = y0.min(b[2]);
        y1 = y1.max(b[3]);
        longest = longest.max(b[1] - b[0]).max(b[3] - b[2]);
    }
    let cell = longest.max(width).max(1e-12);
    let nx = (((x1 - x0) / cell).ceil() as usize).clamp(1, 1 << 22);
    let ny = (((y1 - y0) / cell).ceil() as usize).clamp(1, (1 << 24) / nx.max(1));
    let col = |x: f64| (((x - x0) / cell).floor().max(0.0) as usize).min(nx - 1);
    let row = |y: f64| (((y - y0) / cell).floor().max(0.0) as usize).min(ny - 1);
    // grid range (first column, last column, first row, last row) of each edge
    let range: Vec<[usize; 4]> = placed
        .iter()
        .map(|p| {
            let b = &p.bbox;
            [col(b[0]), col(b[1]), row(b[2]), row(b[3])]
        })
        .collect();
    // counting sort of (grid cell, placed edge)
    let mut start = vec![0u32; nx * ny + 1];
    for &[c0, c1, r0, r1] in &range {
        for r in r0..=r1 {
            for c in c0..=c1 {
                start[r * nx + c + 1] += 1;
            }
        }
    }
    for i in 0..nx * ny {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut items = vec![0u32; start[nx * ny] as usize];
    for (k, &[c0, c1, r0, r1]) in range.iter().enumerate() {
        for r in r0..=r1 {
            for c in c0..=c1 {
                let at = &mut fill[r * nx + c];
                items[*at as usize] = k as u32;
                *at += 1;
            }
        }
    }
    let mut pairs = Vec::new();
    for r in 0..ny {
        for c in 0..nx {
            let cellid = r * nx + c;
            let list = &items[start[cellid] as usize..start[cellid + 1] as usize];
            for (u, &a) in list.iter().enumerate() {
                for &b in &list[u + 1..] {
                    let (ra, rb) = (&range[a as usize], &range[b as usize]);
                    // the pair is listed in the lowest cell both boxes cover
                    if ra[0].max(rb[0]) == c && ra[2].max(rb[2]) == r {
                        pairs.push((a.min(b), a.max(b)));
                    }
                }
            }
        }
    }
    pairs
}

/// Whether two segments share an endpoint (as placed).
fn joined(s: Seg, t: Seg, touch: f64) -> bool {
    let same =
        |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).abs() <= touch && (p[1] - q[1]).abs() <= touch;
    same(s.0, t.0) || same(s.0, t.1) || same(s.1, t.0) || same(s.1, t.1)
}

/// What makes `t` unusable as a tissue, if anything: inverted cells (area <= 0)
/// or self-contact (edges that share no vertex and touch or cross,
/// [`contacts`]). Says which cell or edges. Coincident vertices (an edge of zero
/// length) are a triangular cell's, a valid shape (docs/model.md); two vanished
/// edges of one cell leave it no area, an inversion.
///
/// ```
/// use epiflex::{Params, Tissue, contact::geometry_problem};
/// let t = Tissue::flat(&Params::new(10)).unwrap();
/// assert_eq!(geometry_problem(&t), None);
/// let mut swapped = t.clone();
/// swapped.dofs.chunks_exact_mut(4).for_each(|d| d.swap(1, 3));
/// assert!(geometry_problem(&swapped).unwrap().contains("every cell is inverted"));
/// ```
pub fn geometry_problem(t: &Tissue) -> Option<String> {
    let n = t.n_cells();
    let areas = t.areas();
    let inverted: Vec<usize> = (0..n)
        .filter(|&i| areas[i].is_nan() || areas[i] <= 0.0)
        .collect();
    if inverted.len() == n {
        return Some(format!(
            "every cell is inverted (cell 0 has area {:.3e}): are the apical and basal vertices swapped?",
            areas[0]
        ));
    }
    if let Some(&i) = inverted.first() {
        return Some(format!(
            "cell {i} (between lateral edges {i} and {}) has area {:.3e} <= 0: it is inverted ({} inverted cells)",
            (i + 1) % n,
            areas[i],
            inverted.len()
        ));
    }
    contacts(t, 1).first().map(|c| format!("self-contact: {c}"))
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

    /// The placed edges of a tissue (no images), for the candidate searches.
    fn placed(t: &Tissue) -> Vec<Placed> {
        let n = t.n_cells() as isize;
        let mut v = Vec::new();
        for i in 0..n {
            for seg in [
                (t.apical(i), t.apical(i + 1)),
                (t.basal(i), t.basal(i + 1)),
                (t.basal(i), t.apical(i)),
            ] {
                let b = [
                    seg.0[0].min(seg.1[0]),
                    seg.0[0].max(seg.1[0]),
                    seg.0[1].min(seg.1[1]),
                    seg.0[1].max(seg.1[1]),
                ];
                v.push(Placed {
                    base: v.len(),
                    seg,
                    bbox: b,
                });
            }
        }
        v
    }

    #[test]
    fn the_sweep_and_the_grid_find_the_same_overlapping_boxes() {
        let p = Params::new(25);
        for (amp, noise) in [(0.3, 0.0), (2.0, 0.2), (4.0, 0.5)] {
            let t = Tissue::flat(&p)
                .unwrap()
                .with_mode(amp)
                .with_noise(noise, 11);
            let pl = placed(&t);
            let overlap = |&(a, b): &(u32, u32)| {
                let (x, y) = (&pl[a as usize].bbox, &pl[b as usize].bbox);
                x[0] <= y[1] && y[0] <= x[1] && x[2] <= y[3] && y[2] <= x[3]
            };
            let mut s: Vec<(u32, u32)> = sweep(&pl, usize::MAX).unwrap();
            let mut g: Vec<(u32, u32)> = grid(&pl, 0.5).into_iter().filter(overlap).collect();
            s.sort_unstable();
            g.sort_unstable();
            g.dedup();
            assert_eq!(s, g, "amplitude {amp}");
            // a capped sweep hands over to the grid
            assert!(sweep(&pl, 3).is_none());
        }
    }

    #[test]
    fn the_vertex_of_a_triangular_cell_is_no_contact() {
        // apical vertices 3 and 4 merged: edges meeting there are adjacent
        let p = Params::new(10);
        let mut t = Tissue::flat(&p).unwrap().with_mode(0.5);
        for k in [2, 3] {
            let m = 0.5 * (t.dofs[4 * 3 + k] + t.dofs[4 * 4 + k]);
            t.dofs[4 * 3 + k] = m;
            t.dofs[4 * 4 + k] = m;
        }
        assert!(contacts(&t, 10).is_empty(), "{:?}", contacts(&t, 10));
        assert_eq!(triangular_cells(&t, 1e-3), vec![3]);
        assert!(geometry_problem(&t).is_none());
    }
}
