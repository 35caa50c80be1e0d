//! Stage 3: the APF force of eq. (12) on every flying UAV (MODEL.md section 5).

use crate::agents::{Steering, Target, TargetId, Uav, UavId, UavMode, flying_positions, others_of};
use crate::maps::{ProbabilityMap, SensorKernel};
use crate::planning::forces::{ForceInput, total_force};
use crate::planning::moves::{centre, move_length};
use crate::plugin::Mission;
use crate::scenario::{Params, ReturnPath};
use crate::systems::order::InIdOrder;
use bevy_ecs::prelude::*;
use glam::DVec2;

/// The unit return attraction of a UAV at `cell`: down the geodesic field, or straight to the
/// nearest airport.
pub fn home_direction(mission: &Mission, p: &Params, cell: glam::IVec2) -> DVec2 {
    let here = centre(cell);
    let world = &mission.prepared.world;
    if p.switches.return_path == ReturnPath::Geodesic
        && let Some(g) = &mission.prepared.geodesic
        && let Some(d) = g.descent(cell)
    {
        return (d.as_dvec2() / move_length(d)).normalize_or_zero();
    }
    let nearest = world
        .airports
        .iter()
        .copied()
        .min_by(|a, b| a.distance(here).total_cmp(&b.distance(here)))
        .unwrap_or(here);
    (nearest - here).normalize_or_zero()
}

/// Compute F for every flying UAV.
#[allow(clippy::too_many_arguments)]
pub fn compute_forces(
    mission: Res<Mission>,
    p: Res<Params>,
    prob: Res<ProbabilityMap>,
    kernel: Res<SensorKernel>,
    mut uav_order: InIdOrder<UavId>,
    mut target_order: InIdOrder<TargetId>,
    mut uavs: Query<(&UavId, &Uav, &mut Steering)>,
    targets: Query<&Target, With<TargetId>>,
) {
    let flying = flying_positions(
        uav_order
            .entities()
            .iter()
            .filter_map(|&(_, e)| uavs.get(e).ok())
            .map(|(id, u, _)| (id, u)),
    );
    let free_targets: Vec<DVec2> = target_order
        .entities()
        .iter()
        .filter_map(|&(_, e)| targets.get(e).ok())
        .filter(|t| t.captured.is_none())
        .map(|t| t.pos)
        .collect();
    let mut attractors = free_targets.clone();
    let world = &mission.prepared.world;
    let mut others = Vec::with_capacity(flying.len());
    for (id, uav, mut steer) in &mut uavs {
        if !uav.mode.flying() {
            steer.force = DVec2::ZERO;
            continue;
        }
        others_of(&flying, id.0, &mut others);
        let returning = uav.mode == UavMode::Returning;
        // The prior attraction field: the disc's P-weighted centroid, once its mass suffices.
        attractors.truncate(free_targets.len());
        if let (Some(threshold), false) = (p.prior_attraction, returning) {
            let (mass, centroid) = prob.disc_mass(&kernel, uav.cell.x, uav.cell.y);
            if mass >= threshold {
                attractors.push(centroid);
            }
        }
        let input = ForceInput {
            pos: centre(uav.cell),
            r_safe: p.r_safe,
            r_rep: p.r_rep,
            r_atk: p.r_atk,
            r_uav: p.r_uav,
            obstacles: &world.obstacles,
            others: &others,
            targets: &attractors,
            edges: (p.switches.edge_repulsion && !returning)
                .then(|| (f64::from(p.width), f64::from(p.height))),
            home: returning.then(|| home_direction(&mission, &p, uav.cell)),
        };
        steer.force = total_force(&input);
    }
}
