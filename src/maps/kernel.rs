//! The sensor disc: the cells within R_uav of a UAV and their eq. (9) factors, precomputed once.

use bevy_ecs::prelude::Resource;

/// One row of the disc: offsets `-half..=half` at row offset `dy`.
#[derive(Debug, Clone)]
pub struct KernelRow {
    /// Row offset from the UAV's cell.
    pub dy: i32,
    /// Cells `dx` in `-half..=half` are within R_uav.
    pub half: i32,
    /// Index of this row's first factor in the flat arrays.
    pub start: usize,
}

/// Cells at distance d <= R_uav between cell centres, with the factor
/// `1 - lambda (1 - d^4 / R_uav^4)` of eq. (9) for P (lambda_P) and Aco (lambda_Aco).
#[derive(Debug, Clone, Resource)]
pub struct SensorKernel {
    /// The rows, `dy` ascending.
    pub rows: Vec<KernelRow>,
    /// ln of the P factor, per cell of the disc (row by row, `dx` ascending).
    pub log_p: Vec<f32>,
    /// 1 - P factor (the share of P a search removes), per cell.
    pub removed_p: Vec<f32>,
    /// The Aco factor, per cell.
    pub aco: Vec<f32>,
    /// R_uav.
    pub radius: f64,
}

/// The factor of eq. (9): `1 - lambda (1 - d^4 / R^4)`.
#[inline]
pub fn search_factor(lambda: f64, d: f64, r: f64) -> f64 {
    let q = (d / r).powi(4);
    1.0 - lambda * (1.0 - q)
}

impl SensorKernel {
    /// Build the disc of radius `r` for the two elimination coefficients.
    pub fn new(r: f64, lambda_p: f64, lambda_aco: f64) -> Self {
        Self::with_detection(
            r,
            &crate::scenario::Detection::Quartic(lambda_p),
            lambda_aco,
        )
    }

    /// Build the disc of radius `r` whose P factor is the Bayesian update of a look that found
    /// nothing with the assumed detection model: 1 - pd(d) (MODEL.md section 3: the paper's
    /// `1 - lambda_P (1 - d^4 / R^4)` is `quartic(lambda_P)`'s, computed the same way, bit for
    /// bit), and the Aco factor of eq. (9).
    pub fn with_detection(r: f64, assumed: &crate::scenario::Detection, lambda_aco: f64) -> Self {
        use crate::scenario::Detection;
        let p_factor = |d: f64| match *assumed {
            Detection::Quartic(lambda) => search_factor(lambda, d, r),
            other => 1.0 - other.pd(d, r),
        };
        let ri = r.floor() as i32;
        let (mut rows, mut log_p, mut removed_p, mut aco) = (vec![], vec![], vec![], vec![]);
        for dy in -ri..=ri {
            let rem = r * r - f64::from(dy * dy);
            if rem < 0.0 {
                continue;
            }
            let half = (rem.sqrt() + 1e-9).floor() as i32;
            rows.push(KernelRow {
                dy,
                half,
                start: log_p.len(),
            });
            for dx in -half..=half {
                let d = f64::from(dx * dx + dy * dy).sqrt();
                let fp = p_factor(d);
                log_p.push(libm::log(fp) as f32);
                removed_p.push((1.0 - fp) as f32);
                aco.push(search_factor(lambda_aco, d, r) as f32);
            }
        }
        Self {
            rows,
            log_p,
            removed_p,
            aco,
            radius: r,
        }
    }

    /// Number of cells in the disc.
    pub fn len(&self) -> usize {
        self.log_p.len()
    }

    /// Whether the disc is empty (never, for r >= 0).
    pub fn is_empty(&self) -> bool {
        self.log_p.is_empty()
    }

    /// Visit the on-map part of the disc centred at cell (cx, cy): `f(row_base, x0, k0, n)`, where
    /// map cells `row_base + x0 .. + n` pair with kernel entries `k0 .. k0 + n`.
    #[inline(always)]
    pub fn for_each_span(
        &self,
        width: u32,
        height: u32,
        cx: i32,
        cy: i32,
        mut f: impl FnMut(usize, usize, usize, usize),
    ) {
        for row in &self.rows {
            let y = cy + row.dy;
            if y < 0 || y >= height as i32 {
                continue;
            }
            let x0 = (cx - row.half).max(0);
            let x1 = (cx + row.half).min(width as i32 - 1);
            if x1 < x0 {
                continue;
            }
            let k0 = row.start + (x0 - (cx - row.half)) as usize;
            f(
                y as usize * width as usize,
                x0 as usize,
                k0,
                (x1 - x0 + 1) as usize,
            );
        }
    }
}

/// For each of the 8 moves, the disc offsets a move newly brings within R_uav: cells at distance
/// <= R from the destination and > R from the origin (the sensor's leading crescent).
#[derive(Debug, Clone, Resource)]
pub struct Crescents {
    /// Offsets relative to the UAV's current cell, per move in `NEIGHBOURS` order.
    pub offsets: [Vec<(i32, i32)>; 8],
}

impl Crescents {
    /// Build the crescents of a disc of radius `r`.
    pub fn new(r: f64) -> Self {
        let ri = r.ceil() as i32 + 1;
        let offsets = crate::planning::moves::NEIGHBOURS.map(|d| {
            let mut v = Vec::new();
            for y in -ri..=ri {
                for x in -ri..=ri {
                    let from_dest = f64::from((x - d.x).pow(2) + (y - d.y).pow(2));
                    let from_here = f64::from(x * x + y * y);
                    if from_dest <= r * r && from_here > r * r {
                        v.push((x, y));
                    }
                }
            }
            v
        });
        Self { offsets }
    }

    /// ln of the probability mass the move `dir` (an index into `NEIGHBOURS`) from `cell` newly
    /// brings into the disc: a log-sum-exp over the crescent's on-map cells, exact far from the
    /// bands; -inf when none is on the map.
    pub fn log_mass(&self, prob: &super::ProbabilityMap, dir: usize, cell: glam::IVec2) -> f64 {
        let (w, h) = (prob.width() as i32, prob.height() as i32);
        let log_p = prob.log_p();
        let cells = self.offsets[dir].iter().filter_map(|&(x, y)| {
            let (cx, cy) = (cell.x + x, cell.y + y);
            (cx >= 0 && cy >= 0 && cx < w && cy < h)
                .then(|| f64::from(log_p[super::cell_index(prob.width(), cx, cy)]))
        });
        let max = cells.clone().fold(f64::NEG_INFINITY, f64::max);
        if max == f64::NEG_INFINITY {
            f64::NEG_INFINITY
        } else {
            max + libm::log(cells.map(|l| libm::exp(l - max)).sum::<f64>())
        }
    }

    /// [`Self::log_mass`] with the exps of the polynomial `exp_approx` (2e-7 relative error,
    /// the same on every machine), in one pass (the sum is rescaled when a larger ln P turns
    /// up): for planners that score many crescents a step.
    pub fn log_mass_approx(
        &self,
        prob: &super::ProbabilityMap,
        dir: usize,
        cell: glam::IVec2,
    ) -> f64 {
        let (w, h) = (prob.width() as i32, prob.height() as i32);
        let log_p = prob.log_p();
        let (mut max, mut sum) = (f32::NEG_INFINITY, 0.0f32);
        for &(x, y) in &self.offsets[dir] {
            let (cx, cy) = (cell.x + x, cell.y + y);
            if cx < 0 || cy < 0 || cx >= w || cy >= h {
                continue;
            }
            let l = log_p[super::cell_index(prob.width(), cx, cy)];
            if l > max {
                sum = if max == f32::NEG_INFINITY {
                    0.0
                } else {
                    sum * super::probability::exp_approx(max - l)
                };
                max = l;
            }
            sum += super::probability::exp_approx(l - max);
        }
        if max == f32::NEG_INFINITY {
            f64::NEG_INFINITY
        } else {
            f64::from(max) + libm::log(f64::from(sum))
        }
    }
}
