//! Where the platform can go: the constant-orientation workspace, the total-orientation workspace
//! over a tilt cone, and the reachable tilt per direction at a point.
//!
//! A workspace is sampled on a regular grid of cubic cells: a cell belongs to it when the pose at
//! its centre passes [`super::assess`] (reach, strokes, leg, Euler and platform singularities and
//! the conditioning criterion), and a cell that fails records the first [`Limit`] it meets. The
//! volume is the count of usable cells times the cell volume. Its error is bounded by the
//! **boundary volume**: the cells whose face neighbours do not all share their verdict, which are
//! the only cells the boundary can cross once the grid resolves it; halving the step halves that
//! bound (the boundary's area over the step times the cell volume), and the volumes converge
//! linearly or better ([`Map::boundary_volume`]).

use nalgebra::{Rotation3, Unit, Vector3, Vector6};
use rayon::prelude::*;

use super::{Assessment, Criteria, Limit, assess};
use crate::error::Result;
use crate::kinematics::{euler_angles, orientation::rotation};
use crate::model::Model;

/// Number of tilt axes (evenly spaced azimuths) sampled on the rim of a tilt cone.
pub const CONE_AZIMUTHS: usize = 16;

/// The fractions of the cone's half-angle sampled on each tilt axis (the rim and halfway).
pub const CONE_LEVELS: [f64; 2] = [1.0, 0.5];

/// The largest tilt searched, rad (80°, short of the Euler singularity at 90°).
pub const MAX_TILT: f64 = 80.0 * std::f64::consts::PI / 180.0;

/// Step of the outward march of a tilt search, rad (0.5°); a bisection then refines the first
/// failing step to [`TILT_TOLERANCE`].
const TILT_STEP: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// Width of the final bracket of a tilt search, rad.
pub const TILT_TOLERANCE: f64 = 1e-9;

/// How many times [`auto_grid`] widens a grid whose usable cells touch its edge.
const WIDENINGS: usize = 4;

/// Cells per axis of the coarse scan that [`auto_grid`] starts from.
const COARSE_CELLS: usize = 32;

/// A regular grid of cubic cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// The lower corner of the first cell, in {B}, m.
    pub min: Vector3<f64>,
    /// The cell edge, m.
    pub step: f64,
    /// Cells along x, y, z.
    pub counts: [usize; 3],
}

impl Grid {
    /// The grid with cells of edge `step` covering the box [min, max] (rounded out to whole cells).
    pub fn covering(min: &Vector3<f64>, max: &Vector3<f64>, step: f64) -> Grid {
        let counts = std::array::from_fn(|k| (((max[k] - min[k]) / step).ceil() as usize).max(1));
        Grid { min: *min, step, counts }
    }
    /// The number of cells.
    pub fn len(&self) -> usize {
        self.counts.iter().product()
    }
    /// Whether the grid has no cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The flat index of cell (i, j, k); x varies fastest.
    pub fn index(&self, [i, j, k]: [usize; 3]) -> usize {
        i + self.counts[0] * (j + self.counts[1] * k)
    }
    /// The cell (i, j, k) of a flat index.
    pub fn cell(&self, n: usize) -> [usize; 3] {
        let [a, b, _] = self.counts;
        [n % a, (n / a) % b, n / (a * b)]
    }
    /// The centre of cell (i, j, k), m.
    pub fn centre(&self, c: [usize; 3]) -> Vector3<f64> {
        self.min + Vector3::new(c[0] as f64 + 0.5, c[1] as f64 + 0.5, c[2] as f64 + 0.5) * self.step
    }
    /// The upper corner of the last cell, m.
    pub fn max(&self) -> Vector3<f64> {
        self.min
            + Vector3::new(self.counts[0] as f64, self.counts[1] as f64, self.counts[2] as f64) * self.step
    }
    /// The same box with cells of half the edge.
    pub fn refined(&self) -> Grid {
        Grid { min: self.min, step: self.step / 2.0, counts: self.counts.map(|n| 2 * n) }
    }
}

/// One cell's verdict.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// What limits the cell's pose; `None` when it belongs to the workspace.
    pub limit: Option<Limit>,
    /// The conditioning index κ at the cell's pose (the worst over the orientations tested), where
    /// the cell belongs to the workspace.
    pub condition: Option<f64>,
}

/// A sampled workspace.
#[derive(Debug, Clone, PartialEq)]
pub struct Map {
    /// The grid.
    pub grid: Grid,
    /// The cells, in the grid's flat order.
    pub cells: Vec<Cell>,
}

impl Map {
    /// Whether cell `n` belongs to the workspace.
    pub fn usable(&self, n: usize) -> bool {
        self.cells[n].limit.is_none()
    }
    /// The workspace volume: usable cells times the cell volume, m³.
    pub fn volume(&self) -> f64 {
        self.cells.iter().filter(|c| c.limit.is_none()).count() as f64 * self.grid.step.powi(3)
    }
    /// Whether cell `n` is on the boundary: a face neighbour differs in its verdict (usable or
    /// not), or it is usable on the grid's edge.
    pub fn is_boundary(&self, n: usize) -> bool {
        let c = self.grid.cell(n);
        let own = self.usable(n);
        for axis in 0..3 {
            for step in [-1isize, 1] {
                let v = c[axis] as isize + step;
                if v < 0 || v >= self.grid.counts[axis] as isize {
                    if own {
                        return true;
                    }
                    continue;
                }
                let mut d = c;
                d[axis] = v as usize;
                if self.usable(self.grid.index(d)) != own {
                    return true;
                }
            }
        }
        false
    }
    /// The boundary volume, m³: the volume of the cells on the boundary, which bounds the error
    /// of [`Map::volume`] once the grid resolves the boundary.
    pub fn boundary_volume(&self) -> f64 {
        (0..self.cells.len()).filter(|&n| self.is_boundary(n)).count() as f64 * self.grid.step.powi(3)
    }
    /// Whether a usable cell lies on the grid's edge (the grid clips the workspace).
    pub fn clipped(&self) -> bool {
        (0..self.cells.len()).any(|n| {
            let c = self.grid.cell(n);
            self.usable(n) && (0..3).any(|k| c[k] == 0 || c[k] + 1 == self.grid.counts[k])
        })
    }
    /// The cell that holds position `p`, if the grid does.
    pub fn cell_of(&self, p: &Vector3<f64>) -> Option<usize> {
        let g = &self.grid;
        let mut c = [0; 3];
        for k in 0..3 {
            let v = ((p[k] - g.min[k]) / g.step).floor();
            if !(v >= 0.0 && v < g.counts[k] as f64) {
                return None;
            }
            c[k] = v as usize;
        }
        Some(g.index(c))
    }

    /// The map with only the usable cells joined through faces to the cell at `seed` kept; the
    /// other usable cells become [`Limit::Unconnected`]. Returns the map unchanged, and `false`,
    /// when that cell is not usable.
    pub fn connected_to(mut self, seed: &Vector3<f64>) -> (Map, bool) {
        let Some(start) = self.cell_of(seed).filter(|&n| self.usable(n)) else { return (self, false) };
        let mut reached = vec![false; self.cells.len()];
        let mut stack = vec![start];
        reached[start] = true;
        while let Some(n) = stack.pop() {
            let c = self.grid.cell(n);
            for axis in 0..3 {
                for step in [-1isize, 1] {
                    let v = c[axis] as isize + step;
                    if v < 0 || v >= self.grid.counts[axis] as isize {
                        continue;
                    }
                    let mut d = c;
                    d[axis] = v as usize;
                    let m = self.grid.index(d);
                    if !reached[m] && self.usable(m) {
                        reached[m] = true;
                        stack.push(m);
                    }
                }
            }
        }
        for (n, cell) in self.cells.iter_mut().enumerate() {
            if cell.limit.is_none() && !reached[n] {
                *cell = Cell { limit: Some(Limit::Unconnected), condition: None };
            }
        }
        (self, true)
    }

    /// The usable cells' range of the conditioning index, `None` when no cell is usable.
    pub fn condition_range(&self) -> Option<(f64, f64)> {
        self.cells.iter().filter_map(|c| c.condition).fold(None, |r, k| match r {
            None => Some((k, k)),
            Some((lo, hi)) => Some((lo.min(k), hi.max(k))),
        })
    }
    /// The count of cells of each limit, most frequent first (the usable cells are not counted).
    pub fn limit_counts(&self) -> Vec<(Limit, usize)> {
        let mut counts = std::collections::BTreeMap::new();
        for c in &self.cells {
            if let Some(l) = c.limit {
                *counts.entry(l).or_insert(0usize) += 1;
            }
        }
        let mut v: Vec<_> = counts.into_iter().collect();
        v.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        v
    }
}

/// The pose at position `p` whose orientation is `base` (ψ, θ, φ) rotated by `angle` about
/// `axis` (in {B}).
pub fn tilted_pose(p: &Vector3<f64>, base: &Vector3<f64>, axis: &Vector3<f64>, angle: f64) -> Vector6<f64> {
    let r0 = rotation(base.x, base.y, base.z);
    let r = Rotation3::from_axis_angle(&Unit::new_normalize(*axis), angle).into_inner() * r0;
    let e = euler_angles(&r);
    Vector6::new(p.x, p.y, p.z, e.x, e.y, e.z)
}

/// The horizontal tilt axis of azimuth `a` (rad): tilting about it by a positive angle turns
/// the platform's normal towards the direction (cos a, sin a, 0).
pub fn tilt_axis(a: f64) -> Vector3<f64> {
    Vector3::new(-a.sin(), a.cos(), 0.0)
}

/// The orientations a total-orientation workspace tests: `base` itself, then the rim and half
/// of the tilt cone of half-angle `tilt` about it on [`CONE_AZIMUTHS`] axes.
pub fn cone_orientations(base: &Vector3<f64>, tilt: f64) -> Vec<Vector3<f64>> {
    let mut out = vec![*base];
    if tilt > 0.0 {
        for level in CONE_LEVELS {
            for k in 0..CONE_AZIMUTHS {
                let a = std::f64::consts::TAU * k as f64 / CONE_AZIMUTHS as f64;
                let x = tilted_pose(&Vector3::zeros(), base, &tilt_axis(a), tilt * level);
                out.push(Vector3::new(x[3], x[4], x[5]));
            }
        }
    }
    out
}

/// The verdict at position `p` over every orientation of `orientations` (the first that fails
/// decides; otherwise the worst κ is kept).
fn cell_at(
    model: &Model,
    p: &Vector3<f64>,
    orientations: &[Vector3<f64>],
    criteria: &Criteria,
) -> Result<Cell> {
    let mut worst: f64 = 0.0;
    for o in orientations {
        let x = Vector6::new(p.x, p.y, p.z, o.x, o.y, o.z);
        match assess(model, &x, criteria)? {
            Assessment::Limited(l) => return Ok(Cell { limit: Some(l), condition: None }),
            Assessment::Usable { conditioning, .. } => worst = worst.max(conditioning.condition),
        }
    }
    Ok(Cell { limit: None, condition: Some(worst) })
}

/// The workspace on `grid` of the positions where every orientation of `orientations` is usable
/// (one orientation: the constant-orientation workspace; [`cone_orientations`]: the
/// total-orientation workspace of a tilt cone). Cells are evaluated in parallel.
pub fn map(model: &Model, grid: &Grid, orientations: &[Vector3<f64>], criteria: &Criteria) -> Result<Map> {
    let cells = (0..grid.len())
        .into_par_iter()
        .map(|n| cell_at(model, &grid.centre(grid.cell(n)), orientations, criteria))
        .collect::<Result<Vec<_>>>()?;
    Ok(Map { grid: *grid, cells })
}

/// A grid of cells of edge `step` that holds the workspace of `orientations` connected to home
/// (the whole of it when home is not usable): a coarse scan
/// of a box about home sized by the legs' spans, narrowed to its usable cells plus one coarse cell and two cells,
/// then widened while usable cells touch its edge. A grid of more than `max_cells` cells is refused
/// before it is mapped ([`Error::InvalidInput`](crate::Error::InvalidInput) with its size).
pub fn auto_grid(
    model: &Model,
    orientations: &[Vector3<f64>],
    criteria: &Criteria,
    step: f64,
    max_cells: f64,
) -> Result<Grid> {
    if !(step.is_finite() && step > 0.0) {
        return Err(crate::Error::InvalidInput {
            name: "step",
            reason: format!("must be a positive length in m, got {step}"),
        });
    }
    let home = model.home_pose();
    let centre = Vector3::new(home[0], home[1], home[2]);
    // The legs' span at home bounds how far the platform can move from it (any leg's joint stays
    // within its reach of the base); twice it is ample.
    let pk = crate::kinematics::PoseKinematics::new_ignoring_stroke(model, &home)?;
    let span = (0..6).map(|i| (centre + pk.b_p_i[i] - model.base_point(i)).norm()).fold(0.0, f64::max);
    let half = 2.0 * span.max(model.mechanism().characteristic_length);
    let mut coarse = Grid::covering(
        &(centre - Vector3::repeat(half)),
        &(centre + Vector3::repeat(half)),
        2.0 * half / COARSE_CELLS as f64,
    );
    let scan = map(model, &coarse, orientations, criteria)?.connected_to(&centre).0;
    let (mut lo, mut hi) = (centre, centre);
    for n in 0..scan.cells.len() {
        if scan.usable(n) {
            let c = coarse.centre(coarse.cell(n));
            lo = lo.inf(&c);
            hi = hi.sup(&c);
        }
    }
    // A coarse cell beyond the usable ones, and two fine cells more, so that the usable cells of
    // a refined grid stay inside too.
    let margin = Vector3::repeat(coarse.step + 2.0 * step);
    coarse = Grid::covering(&(lo - margin), &(hi + margin), step);
    for _ in 0..WIDENINGS {
        check_size(&coarse, max_cells)?;
        let m = map(model, &coarse, orientations, criteria)?.connected_to(&centre).0;
        if !m.clipped() {
            break;
        }
        let grow = Vector3::repeat(0.25 * (coarse.max() - coarse.min).max());
        coarse = Grid::covering(&(coarse.min - grow), &(coarse.max() + grow), step);
    }
    check_size(&coarse, max_cells)?;
    Ok(coarse)
}

/// The most cells a grid may have ([`auto_grid`], [`grid_of_about`]): a map of 10⁹ cells is
/// tens of GB and hours of CPU.
pub const MAX_GRID_CELLS: f64 = 1e9;

/// The number of cells of a grid, as f64 (it may exceed usize's range in an absurd request).
pub fn cell_count(grid: &Grid) -> f64 {
    grid.counts.iter().map(|&n| n as f64).product()
}

/// Refuses a grid of more than `max_cells` cells, saying how many and why.
fn check_size(grid: &Grid, max_cells: f64) -> Result<()> {
    let n = cell_count(grid);
    if n > max_cells {
        return Err(crate::Error::InvalidInput {
            name: "step",
            reason: format!(
                "a grid of {} cells ({} x {} x {} at {} m), above the bound of {max_cells:e}: take a larger step",
                crate::number::readable(n),
                grid.counts[0],
                grid.counts[1],
                grid.counts[2],
                crate::number::readable(grid.step)
            ),
        });
    }
    Ok(())
}

/// A grid holding the workspace of `orientations` with about `cells` cells: [`auto_grid`] at a
/// rough step (a quarter of ℓ) sizes the box, then again at the step that divides it into
/// `cells`.
pub fn grid_of_about(
    model: &Model,
    orientations: &[Vector3<f64>],
    criteria: &Criteria,
    cells: f64,
) -> Result<Grid> {
    if !(1.0..=MAX_GRID_CELLS).contains(&cells) {
        return Err(crate::Error::InvalidInput {
            name: "cells",
            reason: format!("must be a number of cells in [1, {MAX_GRID_CELLS:e}], got {cells}"),
        });
    }
    let rough = auto_grid(
        model,
        orientations,
        criteria,
        model.mechanism().characteristic_length / 4.0,
        MAX_GRID_CELLS,
    )?;
    let size = rough.max() - rough.min;
    auto_grid(model, orientations, criteria, (size.x * size.y * size.z / cells).cbrt(), MAX_GRID_CELLS)
}

/// The capabilities at every usable cell of `map` with the platform at orientation `base`
/// (ψ, θ, φ), `None` elsewhere; in parallel.
pub fn capabilities(
    model: &Model,
    map: &Map,
    base: &Vector3<f64>,
    criteria: &Criteria,
    limits: &super::ActuatorLimits,
) -> Vec<Option<super::Capability>> {
    (0..map.cells.len())
        .into_par_iter()
        .map(|n| {
            if !map.usable(n) {
                return None;
            }
            let c = map.grid.centre(map.grid.cell(n));
            match assess(model, &Vector6::new(c.x, c.y, c.z, base.x, base.y, base.z), criteria) {
                Ok(Assessment::Usable { pk, .. }) => Some(super::capability(model, &pk, limits)),
                _ => None,
            }
        })
        .collect()
}

/// The reachable tilt in one direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltLimit {
    /// The azimuth of the tilt direction in {B}, rad: the platform's normal turns towards
    /// (cos a, sin a, 0).
    pub azimuth: f64,
    /// The largest tilt whose every smaller tilt is usable, rad (within [`TILT_TOLERANCE`];
    /// [`MAX_TILT`] when nothing limits it).
    pub tilt: f64,
    /// What limits it (`None` at [`MAX_TILT`]).
    pub limit: Option<Limit>,
}

/// The reachable tilt at position `p` from orientation `base`, for `azimuths` evenly spaced
/// directions: an outward march by 0.5° then a bisection of the first failing step.
pub fn tilt_limits(
    model: &Model,
    p: &Vector3<f64>,
    base: &Vector3<f64>,
    azimuths: usize,
    criteria: &Criteria,
) -> Result<Vec<TiltLimit>> {
    (0..azimuths)
        .into_par_iter()
        .map(|k| {
            let azimuth = std::f64::consts::TAU * k as f64 / azimuths as f64;
            let axis = tilt_axis(azimuth);
            let limit_at = |t: f64| -> Result<Option<Limit>> {
                Ok(assess(model, &tilted_pose(p, base, &axis, t), criteria)?.limit())
            };
            if let Some(l) = limit_at(0.0)? {
                return Ok(TiltLimit { azimuth, tilt: 0.0, limit: Some(l) });
            }
            let mut lo = 0.0;
            let mut failing = None;
            while lo < MAX_TILT {
                let next = (lo + TILT_STEP).min(MAX_TILT);
                match limit_at(next)? {
                    None => lo = next,
                    Some(l) => {
                        failing = Some((next, l));
                        break;
                    }
                }
            }
            let Some((mut hi, mut limit)) = failing else {
                return Ok(TiltLimit { azimuth, tilt: MAX_TILT, limit: None });
            };
            while hi - lo > TILT_TOLERANCE {
                let mid = 0.5 * (lo + hi);
                match limit_at(mid)? {
                    None => lo = mid,
                    Some(l) => {
                        hi = mid;
                        limit = l;
                    }
                }
            }
            Ok(TiltLimit { azimuth, tilt: lo, limit: Some(limit) })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 5 × 4 × 3 cells of 0.1 m from the origin, every one usable.
    fn full_map() -> Map {
        let grid = Grid { min: Vector3::zeros(), step: 0.1, counts: [5, 4, 3] };
        Map { cells: vec![Cell { limit: None, condition: Some(1.0) }; grid.len()], grid }
    }

    /// A point is in the cell whose box [min + c·step, min + (c + 1)·step) holds it; a point
    /// past the grid is in none.
    #[test]
    fn a_point_is_in_the_cell_whose_box_holds_it() {
        let map = full_map();
        let g = &map.grid;
        assert_eq!(map.cell_of(&Vector3::new(0.26, 0.14, 0.05)), Some(g.index([2, 1, 0])));
        assert_eq!(map.cell_of(&Vector3::new(0.499, 0.399, 0.299)), Some(g.index([4, 3, 2])));
        assert_eq!(map.cell_of(&Vector3::new(0.01, 0.01, 0.01)), Some(0));
        assert_eq!(map.cell_of(&Vector3::new(0.51, 0.2, 0.1)), None);
        assert_eq!(map.cell_of(&Vector3::new(-0.01, 0.2, 0.1)), None);
        for n in 0..g.len() {
            assert_eq!(g.index(g.cell(n)), n);
            assert_eq!(map.cell_of(&g.centre(g.cell(n))), Some(n));
        }
    }

    /// Where the workspace fills the grid, the grid clips it, and every usable cell on the
    /// grid's faces is on the boundary: of 5 × 4 × 3 cells all usable, all but the 3 × 2 × 1
    /// inside; with an inside cell unusable, it and its inside neighbours join them.
    #[test]
    fn usable_cells_on_the_grids_faces_are_on_the_boundary() {
        let mut map = full_map();
        let cell = map.grid.step.powi(3);
        assert_eq!(map.boundary_volume(), 54.0 * cell, "{}", map.boundary_volume() / cell);
        assert!(map.clipped());
        // Cell (2, 1, 1) unusable: it (its neighbours differ from it) and its three face
        // neighbours inside the grid, (1, 1, 1), (3, 1, 1) and (2, 2, 1), join the 54.
        let n = map.grid.index([2, 1, 1]);
        map.cells[n] = Cell { limit: Some(Limit::Unconnected), condition: None };
        assert_eq!(map.boundary_volume(), 58.0 * cell, "{}", map.boundary_volume() / cell);
    }
}
