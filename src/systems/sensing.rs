//! Stage 2: every flying UAV's sensor disc updates coverage, pheromone (eq. 9) and the target
//! probability map, and detects the targets within R_uav (MODEL.md section 3).

use crate::agents::{Target, Uav, UavId};
use crate::maps::{CoverageMap, PheromoneMap, ProbabilityMap, SensorKernel};
use crate::planning::moves::centre;
use crate::plugin::Mission;
use crate::scenario::Params;
use bevy_ecs::prelude::*;

/// Apply each flying UAV's disc, in UAV index order.
#[allow(clippy::too_many_arguments)]
pub fn sense(
    mission: Res<Mission>,
    p: Res<Params>,
    kernel: Res<SensorKernel>,
    mut prob: ResMut<ProbabilityMap>,
    mut aco: ResMut<PheromoneMap>,
    mut cov: ResMut<CoverageMap>,
    uavs: Query<(&UavId, &Uav)>,
    mut targets: Query<&mut Target>,
) {
    let k = mission.step;
    let (prob, aco, cov) = (&mut *prob, &mut *aco, &mut *cov);
    for (_, uav) in uavs.iter().sort::<&UavId>() {
        if !uav.mode.flying() {
            continue;
        }
        crate::maps::lanes::wide(
            #[inline(always)]
            || {
                kernel.for_each_span(
                    p.width,
                    p.height,
                    uav.cell.x,
                    uav.cell.y,
                    #[inline(always)]
                    |base, x0, k0, n| {
                        let start = base + x0;
                        prob.search_span(
                            start,
                            &kernel.log_p[k0..k0 + n],
                            &kernel.removed_p[k0..k0 + n],
                        );
                        aco.scale_span(start, &kernel.aco[k0..k0 + n], k);
                        cov.mark_span(start, n);
                    },
                )
            },
        );
        let here = centre(uav.cell);
        for mut t in &mut targets {
            if !t.detected && t.pos.distance(here) <= p.r_uav {
                t.detected = true;
            }
        }
    }
}
