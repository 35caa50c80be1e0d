//! The text panel: step, captured of total, coverage (eq. 16), r_TPM (eq. 17) from
//! [`StepMetrics`], each UAV's mode and resource, the recent mission events from the plugin's
//! messages, the layer, the pace and the keys. Also the camera, framing the map to the right
//! of the panel.

use crate::layers::Layer;
use crate::sim::{self, Launch, ViewerSystems};
use bevy::camera::ScalingMode;
use bevy::prelude::*;
use std::collections::VecDeque;
use std::fmt::Write;
use swarmsearch::agents::{Target, Uav, UavId, UavMode};
use swarmsearch::maps::ProbabilityMap;
use swarmsearch::metrics::StepMetrics;
use swarmsearch::mission::{
    Mission, MissionEnded, ReturnReason, TargetCaptured, UavLanded, UavLost, UavReturning,
};
use swarmsearch::scenario::Params;
use swarmsearch::schedule::SimulationControl;

/// Mission events kept for the panel.
const EVENTS_SHOWN: usize = 8;

/// The panel's share of the window's width, as a fraction of the map's height.
const PANEL: f32 = 0.62;

/// Adds the camera, the panel and the event log.
pub struct OverlayPlugin;

impl Plugin for OverlayPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<EventLog>()
            .add_systems(Startup, spawn)
            .add_systems(
                Update,
                (log_events, write_panel)
                    .chain()
                    .in_set(ViewerSystems::Draw),
            );
    }
}

/// The panel's text entity.
#[derive(Component)]
struct Panel;

/// The most recent mission events, newest last.
#[derive(Resource, Default)]
struct EventLog(VecDeque<String>);

impl EventLog {
    fn push(&mut self, line: String) {
        if self.0.len() == EVENTS_SHOWN {
            self.0.pop_front();
        }
        self.0.push_back(line);
    }
}

fn spawn(mut commands: Commands, prob: Res<ProbabilityMap>) {
    let (w, h) = (prob.width() as f32, prob.height() as f32);
    let m = 0.02 * w.max(h);
    let panel = PANEL * (h + 2.0 * m);
    commands.spawn((
        Camera2d,
        Projection::Orthographic(OrthographicProjection {
            scaling_mode: ScalingMode::AutoMin {
                min_width: w + m + panel,
                min_height: h + 2.0 * m,
            },
            ..OrthographicProjection::default_2d()
        }),
        Transform::from_xyz((w + m - panel) / 2.0, h / 2.0, 0.0),
    ));
    commands.spawn((
        Panel,
        Text::new(""),
        TextFont::from_font_size(14.0),
        TextColor(Color::srgb(0.92, 0.92, 0.95)),
        Node {
            position_type: PositionType::Absolute,
            top: Val::Px(10.0),
            left: Val::Px(12.0),
            ..default()
        },
    ));
}

/// Read the plugin's messages of this frame's steps into the log.
fn log_events(
    mut log: ResMut<EventLog>,
    mut captured: MessageReader<TargetCaptured>,
    mut returning: MessageReader<UavReturning>,
    mut landed: MessageReader<UavLanded>,
    mut lost: MessageReader<UavLost>,
    mut ended: MessageReader<MissionEnded>,
) {
    for c in captured.read() {
        log.push(format!(
            "k {:>5}  UAV {} captured target {}",
            c.step, c.uav, c.target
        ));
    }
    for r in returning.read() {
        let why = match r.reason {
            ReturnReason::Resource => "resource low",
            ReturnReason::AllCaptured => "all captured",
            ReturnReason::Planner => "sent home by its planner",
            ReturnReason::GiveWay => "sent home to give way",
        };
        log.push(format!("k {:>5}  UAV {} returns ({why})", r.step, r.uav));
    }
    for l in landed.read() {
        log.push(format!(
            "k {:>5}  UAV {} landed at airport {}",
            l.step, l.uav, l.airport
        ));
    }
    for l in lost.read() {
        log.push(format!("k {:>5}  UAV {} lost", l.step, l.uav));
    }
    for e in ended.read() {
        let how = if e.timed_out { " (max_steps)" } else { "" };
        log.push(format!("k {:>5}  mission ended{how}", e.step));
    }
}

#[allow(clippy::too_many_arguments)]
fn write_panel(
    mut panel: Single<&mut Text, With<Panel>>,
    launch: Res<Launch>,
    mission: Res<Mission>,
    metrics: Res<StepMetrics>,
    control: Res<SimulationControl>,
    params: Res<Params>,
    layer: Res<Layer>,
    log: Res<EventLog>,
    uavs: Query<(&UavId, &Uav)>,
    targets: Query<&Target>,
) {
    let s = &launch.scenario;
    let total = targets.iter().len();
    let detected = targets.iter().filter(|t| t.detected).count();
    let mut t = String::new();
    let _ = writeln!(
        t,
        "swarmsearch  {}  {}  seed {}",
        s.name,
        mission.method_name(),
        s.seed
    );
    let state = if mission.ended().is_some() {
        "ended".to_string()
    } else if control.paused {
        "paused".to_string()
    } else {
        format!("{} steps/s", sim::steps_per_second(&control, params.step_s))
    };
    let _ = writeln!(
        t,
        "step {} of max {}   [{state}]",
        mission.step(),
        s.max_steps
    );
    let _ = writeln!(
        t,
        "captured {} of {}   (detected {detected})",
        metrics.captured, total
    );
    let _ = writeln!(
        t,
        "coverage {:.1} %   r_TPM {:.1} %",
        100.0 * metrics.coverage,
        100.0 * metrics.tpm_search_rate
    );
    let _ = writeln!(t, "layer: {}", layer.name());
    let _ = writeln!(t);
    let n = uavs.iter().len();
    if n <= 16 {
        let _ = writeln!(t, "UAV  mode        resource");
        for (id, u) in uavs.iter().sort::<&UavId>() {
            let _ = writeln!(
                t,
                "{:>3}  {:<10} {:>8.1}",
                id.0,
                u.mode.as_str(),
                u.resource
            );
        }
    } else {
        // Many UAVs: four to a line, the mode by its first letter.
        let _ = writeln!(t, "UAV mode resource (s/r/w/l/x: searching, returning,");
        let _ = writeln!(t, "waiting, landed, lost)");
        for (i, (id, u)) in uavs.iter().sort::<&UavId>().enumerate() {
            let _ = write!(t, "{:>2} {} {:>6.0}  ", id.0, letter(u.mode), u.resource);
            if i % 4 == 3 || i + 1 == n {
                let _ = writeln!(t);
            }
        }
    }
    let _ = writeln!(t);
    let _ = writeln!(t, "events");
    for line in &log.0 {
        let _ = writeln!(t, "{line}");
    }
    let _ = writeln!(t);
    let _ = writeln!(t, "Space pause/resume   N single step");
    let _ = writeln!(t, "Up/Down faster/slower   L next layer");
    let _ = write!(t, "R restart with the next seed   Esc quit");
    panel.0 = t;
}

fn letter(mode: UavMode) -> char {
    match mode {
        UavMode::Searching => 's',
        UavMode::Returning => 'r',
        UavMode::Waiting => 'w',
        UavMode::Landed => 'l',
        UavMode::Lost => 'x',
    }
}
