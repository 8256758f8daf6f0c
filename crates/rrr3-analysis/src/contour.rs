//! Level curves of a [`Grid`] by marching squares, chained into polylines.

use crate::atlas::Grid;

/// A curve as a list of points.
pub type Polyline = Vec<(f64, f64)>;

/// The level-`level` curves of a grid by marching squares, as polylines in the grid's
/// coordinates. Cells with an unreachable corner are skipped, so a curve stops at the edge
/// of the reachable region. Saddle cells are resolved by the cell-centre average. A grid
/// built by hand with fewer than 2 × 2 nodes, or with `values.len() != nx·ny`, has no cells:
/// no curves.
pub fn contours(grid: &Grid, level: f64) -> Vec<Polyline> {
    let (nx, ny) = (grid.nx, grid.ny);
    if nx < 2 || ny < 2 || grid.values.len() != nx * ny {
        return Vec::new();
    }
    // Edge ids: horizontal edge from node (i, j) to (i+1, j) is 2·(j·nx + i); vertical edge
    // from (i, j) to (i, j+1) is 2·(j·nx + i) + 1.
    let h = |i: usize, j: usize| 2 * (j * nx + i);
    let v = |i: usize, j: usize| 2 * (j * nx + i) + 1;
    let mut segs: Vec<(usize, usize)> = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let c = [
                grid.get(i, j),
                grid.get(i + 1, j),
                grid.get(i + 1, j + 1),
                grid.get(i, j + 1),
            ];
            let [Some(a), Some(b), Some(cc), Some(d)] = c else {
                continue;
            };
            let above = |x: f64| x > level;
            let case = (above(a) as u8)
                | ((above(b) as u8) << 1)
                | ((above(cc) as u8) << 2)
                | ((above(d) as u8) << 3);
            let edges = [h(i, j), v(i + 1, j), h(i, j + 1), v(i, j)];
            let centre_above = above(0.25 * (a + b + cc + d));
            cell_segments(case, centre_above, edges, &mut segs);
        }
    }
    chain(&segs, |e| edge_point(grid, level, e))
}

/// Where the level crosses edge `e` (an edge id of [`contours`]): linear interpolation
/// between its two nodes, an unreachable node taken as on the level.
fn edge_point(grid: &Grid, level: f64, e: usize) -> (f64, f64) {
    let nx = grid.nx;
    let node = e / 2;
    let (i, j) = (node % nx, node / nx);
    let (i2, j2) = if e.is_multiple_of(2) {
        (i + 1, j)
    } else {
        (i, j + 1)
    };
    let (a, b) = (
        grid.get(i, j).unwrap_or(level),
        grid.get(i2, j2).unwrap_or(level),
    );
    let w = if a != b {
        ((level - a) / (b - a)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    (
        grid.x(i) + w * (grid.x(i2) - grid.x(i)),
        grid.y(j) + w * (grid.y(j2) - grid.y(j)),
    )
}

/// The segments of one cell of marching-squares case `case` (bit k set: corner k above the
/// level, corners counter-clockwise from (i, j)), between its edges `[bottom, right, top,
/// left]`; a saddle (cases 5 and 10) is resolved by whether the centre is above.
fn cell_segments(
    case: u8,
    centre_above: bool,
    [bottom, right, top, left]: [usize; 4],
    segs: &mut Vec<(usize, usize)>,
) {
    match case {
        0 | 15 => {}
        1 | 14 => segs.push((left, bottom)),
        2 | 13 => segs.push((bottom, right)),
        3 | 12 => segs.push((left, right)),
        4 | 11 => segs.push((right, top)),
        6 | 9 => segs.push((bottom, top)),
        7 | 8 => segs.push((left, top)),
        5 => {
            // a and cc above
            if centre_above {
                segs.push((left, top));
                segs.push((bottom, right));
            } else {
                segs.push((left, bottom));
                segs.push((right, top));
            }
        }
        10 => {
            // b and d above
            if centre_above {
                segs.push((left, bottom));
                segs.push((right, top));
            } else {
                segs.push((left, top));
                segs.push((bottom, right));
            }
        }
        _ => {}
    }
}

/// Joins segments that share edge points into polylines.
fn chain(segs: &[(usize, usize)], point_on: impl Fn(usize) -> (f64, f64)) -> Vec<Polyline> {
    use std::collections::HashMap;
    let mut at: HashMap<usize, Vec<usize>> = HashMap::with_capacity(segs.len() * 2);
    for (k, &(a, b)) in segs.iter().enumerate() {
        at.entry(a).or_default().push(k);
        at.entry(b).or_default().push(k);
    }
    let mut used = vec![false; segs.len()];
    let mut out = Vec::new();
    let other = |k: usize, e: usize| if segs[k].0 == e { segs[k].1 } else { segs[k].0 };
    let next_from = |e: usize, used: &[bool]| {
        at.get(&e)
            .and_then(|l| l.iter().copied().find(|&k| !used[k]))
    };
    for start in 0..segs.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let mut line = std::collections::VecDeque::new();
        let (a, b) = segs[start];
        line.push_back(a);
        line.push_back(b);
        // forward from b
        let mut e = b;
        while let Some(k) = next_from(e, &used) {
            used[k] = true;
            e = other(k, e);
            line.push_back(e);
        }
        // backward from a
        let mut e = a;
        while let Some(k) = next_from(e, &used) {
            used[k] = true;
            e = other(k, e);
            line.push_front(e);
        }
        out.push(line.into_iter().map(&point_on).collect());
    }
    out
}
