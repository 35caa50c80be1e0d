//! Gizmos over the map, drawn each frame from the plugin's entities: no-fly zones with their
//! R_safe margin, airports, target orbits (eq. 1) and targets (undetected, detected, captured),
//! UAVs with their heading, sensor disc R_uav and trail (from the plugin's [`Recorder`]).

use crate::sim::ViewerSystems;
use bevy::prelude::*;
use swarmsearch::agents::{Target, Uav, UavId, UavMode};
use swarmsearch::maps::ProbabilityMap;
use swarmsearch::metrics::Recorder;
use swarmsearch::scenario::Params;
use swarmsearch::world::{Airport, Obstacle};

/// Steps of trail drawn behind each UAV.
const TRAIL_STEPS: usize = 400;

/// Draws the scene.
pub struct ScenePlugin;

impl Plugin for ScenePlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(
            Update,
            (draw_world, draw_targets, draw_uavs).in_set(ViewerSystems::Draw),
        );
    }
}

/// The colour of a UAV in `mode` (the overlay uses the same).
pub fn mode_colour(mode: UavMode) -> Color {
    match mode {
        UavMode::Waiting => Color::srgb(0.6, 0.6, 0.6),
        UavMode::Searching => Color::srgb(1.0, 1.0, 1.0),
        UavMode::Returning => Color::srgb(1.0, 0.85, 0.2),
        UavMode::Landed => Color::srgb(0.4, 0.8, 1.0),
        UavMode::Lost => Color::srgb(1.0, 0.2, 0.2),
    }
}

/// A marker size in cells: about 6 pixels with the whole map in the window.
fn marker(prob: &ProbabilityMap) -> f32 {
    prob.width().max(prob.height()) as f32 / 130.0
}

fn v(p: glam::DVec2) -> Vec2 {
    Vec2::new(p.x as f32, p.y as f32)
}

fn draw_world(
    mut gizmos: Gizmos,
    params: Res<Params>,
    prob: Res<ProbabilityMap>,
    obstacles: Query<&Obstacle>,
    airports: Query<&Airport>,
) {
    let s = marker(&prob);
    // The map's edge.
    let size = Vec2::new(prob.width() as f32, prob.height() as f32);
    gizmos.rect_2d(size / 2.0, size, Color::srgb(0.5, 0.5, 0.55));
    for o in &obstacles {
        let c = v(o.centre);
        gizmos
            .circle_2d(c, o.radius as f32, Color::srgb(0.75, 0.75, 0.8))
            .resolution(64);
        gizmos
            .circle_2d(
                c,
                (o.radius + params.r_safe) as f32,
                Color::srgba(1.0, 0.55, 0.2, 0.6),
            )
            .resolution(64);
    }
    for a in &airports {
        gizmos.rect_2d(v(a.pos), Vec2::splat(2.0 * s), Color::srgb(0.4, 0.8, 1.0));
    }
}

fn draw_targets(mut gizmos: Gizmos, prob: Res<ProbabilityMap>, targets: Query<&Target>) {
    let s = marker(&prob);
    for t in &targets {
        let o = &t.orbit;
        gizmos
            .ellipse_2d(
                v(o.centre),
                Vec2::new(o.rx as f32, o.ry as f32),
                Color::srgba(1.0, 0.5, 0.8, 0.35),
            )
            .resolution(64);
        let p = v(t.pos);
        if t.captured.is_some() {
            // Captured: a green cross where it stopped.
            let c = Color::srgb(0.2, 1.0, 0.3);
            gizmos.line_2d(p - Vec2::splat(s), p + Vec2::splat(s), c);
            gizmos.line_2d(p + Vec2::new(-s, s), p + Vec2::new(s, -s), c);
        } else if t.detected {
            // Detected: positions shared with the swarm; a ring and a centre dot.
            let c = Color::srgb(1.0, 0.6, 0.1);
            gizmos.circle_2d(p, s, c);
            gizmos.circle_2d(p, s * 0.3, c);
        } else {
            gizmos.circle_2d(p, s, Color::srgb(1.0, 0.15, 0.3));
        }
    }
}

fn draw_uavs(
    mut gizmos: Gizmos,
    params: Res<Params>,
    prob: Res<ProbabilityMap>,
    recorder: Res<Recorder>,
    uavs: Query<(&UavId, &Uav)>,
) {
    let s = marker(&prob);
    let n = uavs.iter().len();
    // Trails from the recorded tracks: the last TRAIL_STEPS rows of every UAV.
    let mut trails: Vec<Vec<Vec2>> = vec![Vec::new(); n];
    let tracks = &recorder.tracks;
    for r in &tracks[tracks.len().saturating_sub(n * TRAIL_STEPS)..] {
        if let Some(t) = trails.get_mut(r.uav as usize) {
            t.push(Vec2::new(r.x as f32, r.y as f32));
        }
    }
    for (id, u) in uavs.iter().sort::<&UavId>() {
        let colour = mode_colour(u.mode);
        let p = Vec2::new(u.cell.x as f32 + 0.5, u.cell.y as f32 + 0.5);
        if let Some(t) = trails.get(id.0 as usize) {
            gizmos.linestrip_2d(t.iter().copied(), colour.with_alpha(0.55));
        }
        if u.mode.flying() {
            gizmos
                .circle_2d(p, params.r_uav as f32, colour.with_alpha(0.35))
                .resolution(48);
        }
        let dir = Vec2::new(u.heading.cos() as f32, u.heading.sin() as f32);
        gizmos
            .arrow_2d(p - dir * s, p + dir * 2.5 * s, colour)
            .with_tip_length(1.5 * s);
    }
}
