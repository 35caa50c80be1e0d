//! `render()`: the whole map as an RGB image: ln P in viridis (the report's colours), searched
//! cells lightened, obstacles grey, targets as dots (white free, orange captured), UAVs as
//! squares in the report's category colours.

use swarmsearch::agents::UavMode;
use swarmsearch::driver::Driver;
use swarmsearch::maps::{CoverageMap, ProbabilityMap, cell_index};
use swarmsearch::mission::Mission;
use swarmsearch::planning::moves::centre;
use swarmsearch::report::heatmap::{Scale, colorize, finite_max};
use swarmsearch::report::palette;

/// The image, (height, width, 3) row-major, row 0 at y = 0; the longer side is `px` pixels.
pub fn render(d: &Driver, px: usize) -> (usize, usize, Vec<u8>) {
    let world = d.world();
    let mission = world.resource::<Mission>();
    let prob = world.resource::<ProbabilityMap>();
    let cov = world.resource::<CoverageMap>();
    let spec = &mission.prepared().world;
    let (w, h) = (spec.width as usize, spec.height as usize);
    let px = px.max(8);
    let scale = px as f64 / w.max(h) as f64;
    let (ow, oh) = (
        ((w as f64 * scale).round() as usize).max(1),
        ((h as f64 * scale).round() as usize).max(1),
    );
    let cell_of = |ox: usize, oy: usize| {
        (
            ((ox as f64 + 0.5) / scale).floor().min(w as f64 - 1.0) as i32,
            ((oy as f64 + 0.5) / scale).floor().min(h as f64 - 1.0) as i32,
        )
    };
    let mut lnp = Vec::with_capacity(ow * oh);
    let mut searched = Vec::with_capacity(ow * oh);
    for oy in 0..oh {
        for ox in 0..ow {
            let (x, y) = cell_of(ox, oy);
            let i = cell_index(spec.width, x, y);
            lnp.push(prob.log_p()[i]);
            searched.push(cov.is_searched(i));
        }
    }
    let max = finite_max(prob.log_p());
    let colours = colorize(&lnp, Scale::Log { max, span: 12.0 });
    let mut img = vec![0u8; ow * oh * 3];
    for (j, c) in colours.iter().enumerate() {
        let (ox, oy) = (j % ow, j / ow);
        let (x, y) = cell_of(ox, oy);
        let q = centre(glam::IVec2::new(x, y));
        let mut rgb = *c;
        if searched[j] {
            for v in &mut rgb {
                *v = ((*v as u16 + 255) / 2) as u8;
            }
        }
        if spec.obstacles.iter().any(|o| o.boundary_distance(q) <= 0.0) {
            let g = palette::OBSTACLE;
            rgb = [g.0, g.1, g.2];
        }
        img[j * 3..j * 3 + 3].copy_from_slice(&rgb);
    }
    let mut dot = |x: f64, y: f64, r: i64, rgb: [u8; 3]| {
        let (cx, cy) = ((x * scale) as i64, (y * scale) as i64);
        for dy in -r..=r {
            for dx in -r..=r {
                let (px, py) = (cx + dx, cy + dy);
                if px >= 0 && py >= 0 && (px as usize) < ow && (py as usize) < oh {
                    let j = (py as usize * ow + px as usize) * 3;
                    img[j..j + 3].copy_from_slice(&rgb);
                }
            }
        }
    };
    let r = (px as i64 / 150).max(1);
    for j in 0..d.target_count() {
        let t = d.target(j);
        let c = if t.captured.is_some() {
            palette::TARGET_CAPTURED
        } else {
            palette::TARGET_FREE
        };
        dot(t.pos.x, t.pos.y, r, [c.0, c.1, c.2]);
    }
    for i in 0..d.uav_count() {
        let u = d.uav(i);
        if matches!(u.mode, UavMode::Landed | UavMode::Waiting) {
            continue;
        }
        let c = palette::category(i);
        let q = centre(u.cell);
        dot(q.x, q.y, r + 1, [c.0, c.1, c.2]);
    }
    (oh, ow, img)
}
