//! The map as one texture, painted from one of the plugin's maps through its read accessors
//! ([`Maps`]; the layer is switched by key): ln P of the probability map (eqs. 3-7 and the
//! search update), Aco of the pheromone map (eqs. 8-9), or the searched cells of the coverage
//! map (eq. 16), with the no-fly zones shaded.
//!
//! Maps wider than [`MAX_TEXELS`] cells are shown at one texel per `block x block` cells (the
//! block's largest ln P, smallest Aco, most recent search), from at most `SAMPLES x SAMPLES`
//! cells of each block.

use crate::sim::ViewerSystems;
use bevy::asset::RenderAssetUsages;
use bevy::image::ImageSampler;
use bevy::prelude::*;
use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat};
use std::time::{Duration, Instant};
use swarmsearch::maps::{Maps, ProbabilityMap};
use swarmsearch::world::Obstacle;

/// The longest side of the texture, in texels.
const MAX_TEXELS: u32 = 1000;

/// Cells sampled along each side of a block.
const SAMPLES: u32 = 4;

/// ln P is shown over this many nats below the initial map's largest value (lower: the darkest
/// colour), a scale fixed for the mission so that colours keep their meaning: the prior's
/// streaks stand out, and a search (ln P += ln f each step under the disc) darkens them.
const LOG_RANGE: f32 = 16.0;

/// A search is shown fading over this many steps on the coverage layer.
const COVERAGE_FADE: f32 = 400.0;

/// Which map the texture shows.
#[derive(Resource, Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Layer {
    /// ln P, the target probability map.
    #[default]
    LogProbability,
    /// Aco, the pheromone map.
    Pheromone,
    /// The searched cells, brighter the more recent the search.
    Coverage,
}

impl Layer {
    /// The layer after this one.
    pub fn next(self) -> Self {
        match self {
            Self::LogProbability => Self::Pheromone,
            Self::Pheromone => Self::Coverage,
            Self::Coverage => Self::LogProbability,
        }
    }

    /// Its name, for the overlay.
    pub fn name(self) -> &'static str {
        match self {
            Self::LogProbability => "log-probability ln P",
            Self::Pheromone => "pheromone Aco",
            Self::Coverage => "coverage (searched cells)",
        }
    }
}

/// Adds the map texture and keeps it current.
pub struct LayersPlugin {
    /// The layer shown first.
    pub first: Layer,
}

impl Plugin for LayersPlugin {
    fn build(&self, app: &mut App) {
        app.insert_resource(self.first)
            .add_systems(Startup, spawn_map)
            .add_systems(Update, paint.in_set(ViewerSystems::Draw));
    }
}

/// The texture and what it shows now.
#[derive(Resource)]
struct MapTexture {
    image: Handle<Image>,
    /// Texture size.
    tw: u32,
    th: u32,
    /// Cells per texel along each axis.
    block: u32,
    /// Map size in cells.
    width: u32,
    height: u32,
    /// Texels whose centre is inside a no-fly zone.
    obstacle: Vec<bool>,
    /// The ln P range of the colours, set at the first painting of that layer (step 0).
    log_scale: Option<(f32, f32)>,
    /// The step and layer painted last, when, and how long painting took.
    painted: Option<(u32, Layer)>,
    at: Instant,
    cost: Duration,
}

fn spawn_map(
    mut commands: Commands,
    mut images: ResMut<Assets<Image>>,
    prob: Res<ProbabilityMap>,
    obstacles: Query<&Obstacle>,
) {
    let (width, height) = (prob.width(), prob.height());
    let block = width.max(height).div_ceil(MAX_TEXELS).max(1);
    let (tw, th) = (width.div_ceil(block), height.div_ceil(block));
    let mut image = Image::new_fill(
        Extent3d {
            width: tw,
            height: th,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        &[0, 0, 0, 255],
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::MAIN_WORLD | RenderAssetUsages::RENDER_WORLD,
    );
    image.sampler = ImageSampler::nearest();
    let handle = images.add(image);
    let size = Vec2::new((tw * block) as f32, (th * block) as f32);
    commands.spawn((
        Sprite {
            image: handle.clone(),
            custom_size: Some(size),
            ..default()
        },
        Transform::from_translation((size / 2.0).extend(0.0)),
    ));
    // Shade the texels whose centre cell lies in a no-fly zone (each zone's bounding box only).
    let mut obstacle = vec![false; (tw * th) as usize];
    let b = f64::from(block);
    for o in &obstacles {
        let lo = ((o.centre - o.radius) / b).floor().max(glam::DVec2::ZERO);
        let hi = ((o.centre + o.radius) / b).ceil();
        for ty in lo.y as u32..(hi.y as u32).min(th) {
            for tx in lo.x as u32..(hi.x as u32).min(tw) {
                let c = glam::DVec2::new((f64::from(tx) + 0.5) * b, (f64::from(ty) + 0.5) * b);
                if o.boundary_distance(c) < 0.0 {
                    obstacle[(ty * tw + tx) as usize] = true;
                }
            }
        }
    }
    commands.insert_resource(MapTexture {
        image: handle,
        tw,
        th,
        block,
        width,
        height,
        obstacle,
        log_scale: None,
        painted: None,
        at: Instant::now(),
        cost: Duration::ZERO,
    });
}

/// Repaint when the step or the layer changed; on maps that take long to paint, at most every
/// fourth frame's worth of that time.
fn paint(
    mut tex: ResMut<MapTexture>,
    mut images: ResMut<Assets<Image>>,
    layer: Res<Layer>,
    maps: Maps,
) {
    let now = (maps.step(), *layer);
    let layer_changed = tex.painted.map(|(_, l)| l) != Some(*layer);
    if tex.painted == Some(now) || (!layer_changed && tex.at.elapsed() < tex.cost * 4) {
        return;
    }
    let start = Instant::now();
    let mut values = sample(&tex, *layer, &maps);
    if *layer == Layer::LogProbability {
        let (lo, hi) = *tex.log_scale.get_or_insert_with(|| log_range(&values));
        for v in &mut values {
            *v = ((*v - lo) / (hi - lo).max(f32::EPSILON)).clamp(0.0, 1.0);
        }
    }
    let Some(mut image) = images.get_mut(&tex.image) else {
        return;
    };
    let Some(data) = image.data.as_mut() else {
        return;
    };
    let (tw, th) = (tex.tw as usize, tex.th as usize);
    for ty in 0..th {
        // Texture rows run downwards; cell rows upwards (y up, as in the world).
        let row = th - 1 - ty;
        for tx in 0..tw {
            let i = ty * tw + tx;
            let rgb = if tex.obstacle[i] {
                [70, 70, 76]
            } else {
                colour(*layer, values[i])
            };
            let o = (row * tw + tx) * 4;
            data[o..o + 3].copy_from_slice(&rgb);
            data[o + 3] = 255;
        }
    }
    tex.painted = Some(now);
    tex.at = Instant::now();
    tex.cost = start.elapsed();
}

/// The ln P range the colours span: the [`LOG_RANGE`] nats below the largest of `values`.
fn log_range(values: &[f32]) -> (f32, f32) {
    let hi = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    if hi.is_finite() {
        (hi - LOG_RANGE, hi)
    } else {
        (0.0, 1.0)
    }
}

/// Each texel's value, row by row from y = 0: in [0, 1], except ln P as it is (the caller
/// scales it).
fn sample(tex: &MapTexture, layer: Layer, maps: &Maps) -> Vec<f32> {
    let (b, w, h) = (tex.block, tex.width, tex.height);
    let k = maps.step();
    let n = b.min(SAMPLES);
    // Offsets of the sampled cells within a block, spread evenly.
    let offsets: Vec<u32> = (0..n).map(|j| (2 * j + 1) * b / (2 * n)).collect();
    let cell = |x: u32, y: u32| -> f32 {
        let (x, y) = (x as i32, y as i32);
        let v = match layer {
            Layer::LogProbability => maps.log_probability(x, y),
            // The block's smallest Aco (its most recently searched cell): the largest of -Aco.
            Layer::Pheromone => maps.pheromone(x, y).map(|a| -a),
            Layer::Coverage => maps.last_search(x, y).map(|last| match last {
                0 => f32::NEG_INFINITY,
                last => last as f32,
            }),
        };
        v.unwrap_or(f32::NEG_INFINITY)
    };
    let mut out = Vec::with_capacity((tex.tw * tex.th) as usize);
    for ty in 0..tex.th {
        for tx in 0..tex.tw {
            let mut best = f32::NEG_INFINITY;
            for &dy in &offsets {
                let y = (ty * b + dy).min(h - 1);
                for &dx in &offsets {
                    best = best.max(cell((tx * b + dx).min(w - 1), y));
                }
            }
            out.push(best);
        }
    }
    match layer {
        Layer::LogProbability => {}
        Layer::Pheromone => {
            let (lo, hi) = (maps.aco.min(), maps.aco.max());
            for v in &mut out {
                *v = ((-*v - lo) / (hi - lo).max(f32::EPSILON)).clamp(0.0, 1.0);
            }
        }
        Layer::Coverage => {
            for v in &mut out {
                *v = if v.is_finite() {
                    // 1 for a search this step, down to 0.25 for one COVERAGE_FADE steps ago.
                    let age = k as f32 - *v;
                    0.25 + 0.75 * (1.0 - age / COVERAGE_FADE).clamp(0.0, 1.0)
                } else {
                    0.0
                };
            }
        }
    }
    out
}

/// The colour of value `t` in [0, 1] on `layer`'s scale.
fn colour(layer: Layer, t: f32) -> [u8; 3] {
    match layer {
        // A viridis-like ramp: dark blue (unlikely) to yellow (likely).
        Layer::LogProbability => ramp(
            &[
                [38, 20, 70],
                [52, 78, 140],
                [33, 145, 140],
                [94, 201, 98],
                [253, 231, 37],
            ],
            t,
        ),
        // Aco: dark (aco_min, just searched) through blue (the initial mid value) to pale green
        // (aco_max).
        Layer::Pheromone => ramp(
            &[[12, 12, 22], [30, 60, 110], [60, 140, 160], [200, 235, 200]],
            t,
        ),
        Layer::Coverage if t == 0.0 => [28, 30, 44],
        Layer::Coverage => ramp(&[[40, 70, 90], [90, 200, 230], [220, 250, 255]], t),
    }
}

/// Linear interpolation between evenly spaced colour stops.
fn ramp(stops: &[[u8; 3]], t: f32) -> [u8; 3] {
    let x = t.clamp(0.0, 1.0) * (stops.len() - 1) as f32;
    let i = (x.floor() as usize).min(stops.len() - 2);
    let f = x - i as f32;
    let (a, b) = (stops[i], stops[i + 1]);
    std::array::from_fn(|c| {
        (f32::from(a[c]) + f * (f32::from(b[c]) - f32::from(a[c]))).round() as u8
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_hits_its_stops_and_clamps() {
        let stops = [[0, 0, 0], [100, 200, 250], [200, 0, 50]];
        assert_eq!(ramp(&stops, 0.0), [0, 0, 0]);
        assert_eq!(ramp(&stops, 0.5), [100, 200, 250]);
        assert_eq!(ramp(&stops, 0.25), [50, 100, 125]);
        assert_eq!(ramp(&stops, 1.0), [200, 0, 50]);
        assert_eq!(ramp(&stops, 7.0), [200, 0, 50]);
        assert_eq!(ramp(&stops, -1.0), [0, 0, 0]);
    }

    #[test]
    fn layers_cycle_through_all_three() {
        let l = Layer::default();
        assert_eq!(l, Layer::LogProbability);
        assert_eq!(l.next().next().next(), l);
        assert_ne!(l.next(), l);
        assert_ne!(l.next().next(), l.next());
    }
}
