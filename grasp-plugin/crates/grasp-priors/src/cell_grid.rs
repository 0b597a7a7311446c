//! A uniform cell grid over a point cloud for radius queries, without hashing.
//!
//! Points are binned into cubic cells of side `side` (cell `⌊p / side⌋` per axis) and stored
//! **in cell order**: cells sorted by `(x, y, z)` with `z` fastest, and inside a cell by their
//! index in the input cloud. Cells `(x, y, z − 1 ..= z + 1)` are then one contiguous run of
//! points, so a query visits its 27 neighbour cells as 9 slices, in exactly the order of
//! `for dx { for dy { for dz { for point in cell (by index) } } }`. That order matters:
//! [`LocalGeometry`](super::local::LocalGeometry) accumulates weighted sums in it, and the
//! features must not change by a bit.
//!
//! Two layouts give the start of each cell's run:
//!
//! * **dense**: an offset per cell of the cloud's bounding box (x-major, z fastest), one array
//!   lookup per run — used while the box has at most [`DENSE_CELL_LIMIT`] cells (4 MiB of
//!   offsets);
//! * **sorted**: the occupied cells' keys, sorted, with their start offsets, and two binary
//!   searches per run — for sparse or huge clouds, so memory stays `O(points)`.

use std::ops::Range;

use nalgebra::Vector3;

/// Largest bounding box, in cells, indexed by a dense offset array (`u32` per cell, so
/// 4 MiB); larger boxes use the sorted-cell index.
pub const DENSE_CELL_LIMIT: usize = 1 << 20;

/// Integer cell coordinates.
type Cell = [i64; 3];

/// The cell of `p` for cells of side `side` (`as` saturates; a NaN coordinate maps to 0).
pub fn cell_of(p: &Vector3<f64>, side: f64) -> Cell {
    [
        (p.x / side).floor() as i64,
        (p.y / side).floor() as i64,
        (p.z / side).floor() as i64,
    ]
}

/// Where each cell's run of points starts.
#[derive(Clone, Debug)]
enum Layout {
    /// An offset for every cell of the bounding box `min ..= min + dims − 1`, x-major, z
    /// fastest, plus one past the end.
    Dense {
        min: Cell,
        dims: [usize; 3],
        starts: Vec<u32>,
    },
    /// The occupied cells in increasing order and the start of each one's run, plus one past
    /// the end.
    Sorted { keys: Vec<Cell>, starts: Vec<u32> },
}

/// A point cloud binned into cells of a fixed side, for visiting the 27 cells around a query.
#[derive(Clone, Debug)]
pub struct CellGrid {
    side: f64,
    /// The points' x, y and z coordinates, in cell order.
    coords: [Vec<f64>; 3],
    /// `order[i]`: the index in the input cloud of point `i` of `coords`.
    order: Vec<u32>,
    layout: Layout,
}

impl CellGrid {
    /// Bins `points` (finite) into cells of side `side` (positive), dense while the bounding
    /// box has at most [`DENSE_CELL_LIMIT`] cells.
    pub fn new(points: &[Vector3<f64>], side: f64) -> Self {
        Self::with_dense_limit(points, side, DENSE_CELL_LIMIT)
    }

    /// [`CellGrid::new`] with another limit on the dense layout's cell count (0: always
    /// sorted).
    pub fn with_dense_limit(points: &[Vector3<f64>], side: f64, dense_limit: usize) -> Self {
        assert!(
            points.len() < u32::MAX as usize,
            "a cell grid holds fewer than 2^32 - 1 points"
        );
        let cells: Vec<Cell> = points.iter().map(|p| cell_of(p, side)).collect();
        let Some(dims) = bounding_dims(&cells).filter(|(_, d)| cell_count(d) <= dense_limit) else {
            return Self::sorted(points, side, &cells);
        };
        let (min, dims) = dims;
        let n_cells = cell_count(&dims);
        let linear: Vec<usize> = cells
            .iter()
            .map(|c| {
                let o = |a: usize| (c[a] - min[a]) as usize;
                (o(0) * dims[1] + o(1)) * dims[2] + o(2)
            })
            .collect();
        // Counting sort by cell: stable, so a cell keeps its points in input order.
        let mut starts = vec![0u32; n_cells + 1];
        for &l in &linear {
            starts[l + 1] += 1;
        }
        for k in 0..n_cells {
            starts[k + 1] += starts[k];
        }
        let mut next = starts.clone();
        let mut order = vec![0u32; points.len()];
        for (i, &l) in linear.iter().enumerate() {
            order[next[l] as usize] = i as u32;
            next[l] += 1;
        }
        Self {
            side,
            coords: arrange(points, &order),
            order,
            layout: Layout::Dense { min, dims, starts },
        }
    }

    fn sorted(points: &[Vector3<f64>], side: f64, cells: &[Cell]) -> Self {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        // Stable: a cell keeps its points in input order.
        order.sort_by_key(|&i| cells[i as usize]);
        let (mut keys, mut starts) = (Vec::new(), Vec::new());
        for (k, &i) in order.iter().enumerate() {
            let c = cells[i as usize];
            if keys.last() != Some(&c) {
                keys.push(c);
                starts.push(k as u32);
            }
        }
        starts.push(order.len() as u32);
        Self {
            side,
            coords: arrange(points, &order),
            order,
            layout: Layout::Sorted { keys, starts },
        }
    }

    /// The points' x, y and z coordinates, in cell order (the ranges of
    /// [`CellGrid::for_each_run`] index these).
    pub fn coords(&self) -> [&[f64]; 3] {
        [&self.coords[0], &self.coords[1], &self.coords[2]]
    }

    /// The input index of each point of [`CellGrid::coords`].
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Whether the dense layout was chosen.
    pub fn is_dense(&self) -> bool {
        matches!(self.layout, Layout::Dense { .. })
    }

    /// Calls `f` with the non-empty runs of points in the 27 cells around the cell of `q`:
    /// for `dx` then `dy` in `−1..=1`, the cells `dz = −1..=1` as one range of
    /// [`CellGrid::coords`].
    #[inline]
    pub fn for_each_run(&self, q: &Vector3<f64>, mut f: impl FnMut(Range<usize>)) {
        let c = cell_of(q, self.side);
        // The cells z − 1 ..= z + 1 that exist as i64 (saturation drops the missing ones).
        let (z0, z1) = (c[2].saturating_sub(1), c[2].saturating_add(1));
        match &self.layout {
            Layout::Dense { min, dims, starts } => {
                let offset = |v: i64, a: usize| {
                    let o = i128::from(v) - i128::from(min[a]);
                    (0..dims[a] as i128).contains(&o).then_some(o as usize)
                };
                let (lo, hi) = (i128::from(min[2]), i128::from(min[2]) + dims[2] as i128 - 1);
                let (z0, z1) = (i128::from(z0).max(lo), i128::from(z1).min(hi));
                if z0 > z1 {
                    return;
                }
                let (z0, z1) = ((z0 - lo) as usize, (z1 - lo) as usize);
                for dx in -1..=1 {
                    let Some(ix) = c[0].checked_add(dx).and_then(|x| offset(x, 0)) else {
                        continue;
                    };
                    for dy in -1..=1 {
                        let Some(iy) = c[1].checked_add(dy).and_then(|y| offset(y, 1)) else {
                            continue;
                        };
                        let row = (ix * dims[1] + iy) * dims[2];
                        let (a, b) = (starts[row + z0] as usize, starts[row + z1 + 1] as usize);
                        if a < b {
                            f(a..b);
                        }
                    }
                }
            }
            Layout::Sorted { keys, starts } => {
                for dx in -1..=1 {
                    let Some(x) = c[0].checked_add(dx) else {
                        continue;
                    };
                    for dy in -1..=1 {
                        let Some(y) = c[1].checked_add(dy) else {
                            continue;
                        };
                        let a = keys.partition_point(|k| *k < [x, y, z0]);
                        let b = a + keys[a..].partition_point(|k| *k <= [x, y, z1]);
                        let (a, b) = (starts[a] as usize, starts[b] as usize);
                        if a < b {
                            f(a..b);
                        }
                    }
                }
            }
        }
    }
}

/// The coordinates of `points` taken in `order`, axis by axis.
fn arrange(points: &[Vector3<f64>], order: &[u32]) -> [Vec<f64>; 3] {
    std::array::from_fn(|a| order.iter().map(|&i| points[i as usize][a]).collect())
}

/// The bounding box of `cells` as its minimum and extent per axis, or `None` for no cells or
/// an extent that does not fit a `usize`.
fn bounding_dims(cells: &[Cell]) -> Option<(Cell, [usize; 3])> {
    let first = *cells.first()?;
    let (mut min, mut max) = (first, first);
    for c in cells {
        for a in 0..3 {
            min[a] = min[a].min(c[a]);
            max[a] = max[a].max(c[a]);
        }
    }
    let mut dims = [0usize; 3];
    for a in 0..3 {
        dims[a] = usize::try_from(i128::from(max[a]) - i128::from(min[a]) + 1).ok()?;
    }
    Some((min, dims))
}

/// `dims[0] · dims[1] · dims[2]`, saturating.
fn cell_count(dims: &[usize; 3]) -> usize {
    dims.iter().fold(1usize, |n, &d| n.saturating_mul(d))
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use rand::rngs::StdRng;
    use rand::{RngExt, SeedableRng};

    use super::*;

    /// The input indices the grid visits around `q`, in visiting order.
    fn visited(grid: &CellGrid, q: &Vector3<f64>) -> Vec<u32> {
        let mut v = Vec::new();
        grid.for_each_run(q, |r| v.extend_from_slice(&grid.order()[r]));
        v
    }

    /// The previous index: a `HashMap` from cell to input indices, visited cell by cell.
    fn hashed(points: &[Vector3<f64>], side: f64, q: &Vector3<f64>) -> Vec<u32> {
        let mut cells: HashMap<Cell, Vec<u32>> = HashMap::new();
        for (i, p) in points.iter().enumerate() {
            cells.entry(cell_of(p, side)).or_default().push(i as u32);
        }
        let c = cell_of(q, side);
        let mut v = Vec::new();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(ids) = cells.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        v.extend_from_slice(ids);
                    }
                }
            }
        }
        v
    }

    /// Within `side` of `q`, by the features' own test `|p − q|² < side²`.
    fn within(points: &[Vector3<f64>], side: f64, q: &Vector3<f64>, ids: &[u32]) -> Vec<u32> {
        let mut v: Vec<u32> = ids
            .iter()
            .copied()
            .filter(|&i| (points[i as usize] - q).norm_squared() < side * side)
            .collect();
        v.sort_unstable();
        v
    }

    fn brute_force(points: &[Vector3<f64>], side: f64, q: &Vector3<f64>) -> Vec<u32> {
        let all: Vec<u32> = (0..points.len() as u32).collect();
        within(points, side, q, &all)
    }

    /// Random clouds, some with every coordinate on the cell borders (side a power of two, so
    /// `p / side` is exact), and queries near and on the cloud.
    fn check(points: &[Vector3<f64>], side: f64, queries: &[Vector3<f64>]) {
        let grids = [
            CellGrid::new(points, side),
            CellGrid::with_dense_limit(points, side, 0),
        ];
        assert!(!grids[1].is_dense());
        for grid in &grids {
            let mut order = grid.order().to_vec();
            order.sort_unstable();
            assert_eq!(order, (0..points.len() as u32).collect::<Vec<_>>());
            for q in queries {
                let v = visited(grid, q);
                assert_eq!(v, hashed(points, side, q), "visiting order at {q:?}");
                assert_eq!(
                    within(points, side, q, &v),
                    brute_force(points, side, q),
                    "neighbours of {q:?} (dense: {})",
                    grid.is_dense()
                );
            }
        }
    }

    #[test]
    fn runs_match_the_hashed_cells_and_a_brute_force_search() {
        let mut rng = StdRng::seed_from_u64(7);
        for trial in 0..40 {
            let n = rng.random_range(0..400);
            let side = if trial % 2 == 0 { 0.25 } else { 0.037 };
            let on_borders = trial % 4 == 0;
            let coord = |rng: &mut StdRng| {
                if on_borders {
                    // Multiples of side / 2: half of them exactly on a cell border.
                    f64::from(rng.random_range(-6i32..6)) * side / 2.0
                } else {
                    rng.random_range(-0.4..0.4)
                }
            };
            let points: Vec<Vector3<f64>> = (0..n)
                .map(|_| Vector3::new(coord(&mut rng), coord(&mut rng), coord(&mut rng)))
                .collect();
            let mut queries: Vec<Vector3<f64>> = (0..60)
                .map(|_| Vector3::new(coord(&mut rng), coord(&mut rng), coord(&mut rng)))
                .collect();
            // Far outside the box, and on the cloud's own points.
            queries.push(Vector3::new(5.0, -3.0, 0.1));
            queries.push(Vector3::new(f64::NAN, 0.0, 0.0));
            queries.extend(points.iter().take(20).copied());
            check(&points, side, &queries);
        }
    }

    #[test]
    fn an_empty_cloud_has_no_runs() {
        for grid in [
            CellGrid::new(&[], 0.03),
            CellGrid::with_dense_limit(&[], 0.03, 0),
        ] {
            assert!(visited(&grid, &Vector3::zeros()).is_empty());
            assert!(grid.order().is_empty() && grid.coords()[0].is_empty());
        }
    }

    #[test]
    fn a_huge_sparse_cloud_falls_back_to_the_sorted_index() {
        let mut rng = StdRng::seed_from_u64(3);
        // Two clusters 1 km apart: 33,000³ cells of 3 cm, a few hundred occupied.
        let points: Vec<Vector3<f64>> = (0..300)
            .map(|i| {
                let c = if i % 2 == 0 { 0.0 } else { 1000.0 };
                Vector3::from_fn(|_, _| c + rng.random_range(-0.1..0.1))
            })
            .collect();
        let grid = CellGrid::new(&points, 0.03);
        assert!(!grid.is_dense());
        let queries: Vec<Vector3<f64>> = points.iter().map(|p| p.add_scalar(0.01)).collect();
        check(&points, 0.03, &queries);
        // A compact cloud is dense.
        assert!(CellGrid::new(&points[..1], 0.03).is_dense());
    }

    #[test]
    fn extreme_coordinates_neither_overflow_nor_panic() {
        let side = 1e-300;
        let points = vec![
            Vector3::new(1e300, -1e300, 0.0),
            Vector3::new(-1e300, 1e300, 0.0),
            Vector3::new(0.0, 0.0, 0.0),
        ];
        let queries = [
            Vector3::new(1e300, -1e300, 0.0),
            Vector3::new(f64::INFINITY, 0.0, f64::NEG_INFINITY),
            Vector3::zeros(),
        ];
        for grid in [
            CellGrid::new(&points, side),
            CellGrid::with_dense_limit(&points, side, 0),
        ] {
            for q in &queries {
                let v = visited(&grid, q);
                assert_eq!(within(&points, side, q, &v), brute_force(&points, side, q));
            }
        }
    }
}
