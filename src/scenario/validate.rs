//! Range and consistency checks of a parsed scenario. Each problem names its field path.

use super::{Airports, Detection, MotionModel, Scenario, WorldSource};
use std::f64::consts::PI;
use std::path::Path;

/// Fastest target accepted, cells per step (the UAVs fly at 1 to 1.41).
pub const MAX_TARGET_SPEED: f64 = 1000.0;

/// Largest map accepted, in cells (about 12 bytes per cell are needed for all maps).
pub const MAX_CELLS: u64 = 100_000_000;

/// Largest memory the per-UAV maps of limited communication may take, bytes (each UAV keeps
/// ln P, the pheromone and its search steps: 12 bytes a cell).
pub const MAX_PER_UAV_MAP_BYTES: u64 = 4 << 30;

/// Bytes a cell of one UAV's own maps takes under limited communication.
pub const PER_UAV_BYTES_PER_CELL: u64 = 12;

/// One invalid value.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Field path, as used by `--set` (e.g. `uavs.r_safe`).
    pub path: String,
    /// What is wrong and what would be valid.
    pub message: String,
    /// (line, column) of the field in the file, when it is written there.
    pub position: Option<(usize, usize)>,
}

impl Problem {
    /// `file:line:col: path: message`.
    pub fn display_in(&self, file: &Path) -> String {
        match self.position {
            Some((l, c)) => format!(
                "{}:{l}:{c}: {}: {}",
                file.display(),
                self.path,
                self.message
            ),
            None => format!("{}: {}", self.path, self.message),
        }
    }
}

/// A number as a person reads it: plain, or in exponent form when very large or small.
fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

struct Checker(Vec<Problem>);

impl Checker {
    fn fail(&mut self, path: &str, message: String) {
        self.0.push(Problem {
            path: path.into(),
            message,
            position: None,
        });
    }
    fn finite(&mut self, path: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.fail(path, format!("must be a finite number, got {}", num(v)));
            false
        }
    }
    fn positive(&mut self, path: &str, v: f64) {
        if self.finite(path, v) && v <= 0.0 {
            self.fail(path, format!("must be > 0, got {}", num(v)));
        }
    }
    fn non_negative(&mut self, path: &str, v: f64) {
        if self.finite(path, v) && v < 0.0 {
            self.fail(path, format!("must be >= 0, got {}", num(v)));
        }
    }
    fn within(&mut self, path: &str, v: f64, lo: f64, hi: f64, what: &str) {
        if self.finite(path, v) && !(lo..=hi).contains(&v) {
            self.fail(path, format!("must be in {what}, got {}", num(v)));
        }
    }
    fn count(&mut self, path: &str, v: u64, lo: u64, hi: u64) {
        if !(lo..=hi).contains(&v) {
            self.fail(path, format!("must be an integer in [{lo}, {hi}], got {v}"));
        }
    }
    fn range(&mut self, path: &str, r: (f64, f64)) {
        if self.finite(path, r.0) && self.finite(path, r.1) && !(0.0 < r.0 && r.0 <= r.1) {
            self.fail(
                path,
                format!("must be (low, high) with 0 < low <= high, got {r:?}"),
            );
        }
    }
}

/// Every problem of a scenario; empty when it is valid.
pub fn validate(s: &Scenario) -> Vec<Problem> {
    let mut c = Checker(Vec::new());
    let (w, h) = (s.map.width as f64, s.map.height as f64);
    c.count("map.width", s.map.width.into(), 8, 100_000);
    c.count("map.height", s.map.height.into(), 8, 100_000);
    let cells = u64::from(s.map.width) * u64::from(s.map.height);
    if cells > MAX_CELLS {
        c.fail(
            "map.width",
            format!("map of {cells} cells is too large (at most {MAX_CELLS})"),
        );
    }
    c.positive("map.cell_km", s.map.cell_km);
    c.positive("map.step_s", s.map.step_s);
    c.count("max_steps", s.max_steps.into(), 1, 10_000_000);
    if crate::methods::find(&s.method).is_none() {
        c.fail(
            "method",
            format!(
                "unknown method {:?}; valid: {}",
                s.method,
                crate::methods::names()
            ),
        );
    }
    if crate::planners::find(&s.planner).is_none() {
        c.fail(
            "planner",
            format!(
                "unknown planner {:?}; valid: {}",
                s.planner,
                crate::planners::names()
            ),
        );
    }
    let u = &s.uavs;
    c.count("uavs.count", u.count.into(), 1, 4096);
    c.positive("uavs.resource", u.resource);
    c.within("uavs.phi_max", u.phi_max, f64::MIN_POSITIVE, PI, "(0, pi]");
    let hard = s
        .decision
        .hard_constraints
        .unwrap_or(s.profile != crate::scenario::Profile::Literal);
    if hard && u.phi_max.is_finite() && u.phi_max + 1e-9 < std::f64::consts::FRAC_PI_4 {
        c.fail(
            "uavs.phi_max",
            format!(
                "must be at least pi/4 ({:.4}, 45 degrees) with hard constraints, got {}: moves \
                 are at multiples of 45 degrees, so a smaller turn limit allows no turn and every \
                 UAV would have to leave the map (or set decision.hard_constraints: false)",
                std::f64::consts::FRAC_PI_4,
                u.phi_max
            ),
        );
    }
    c.positive("uavs.r_safe", u.r_safe);
    c.positive("uavs.r_rep", u.r_rep);
    if u.r_safe.is_finite() && u.r_rep.is_finite() && u.r_safe >= u.r_rep {
        c.fail(
            "uavs.r_rep",
            format!("must be > uavs.r_safe ({}), got {}", u.r_safe, u.r_rep),
        );
    }
    c.non_negative("uavs.lambda_e", u.lambda_e);
    if let Some(r) = u.e_reserve {
        c.non_negative("uavs.e_reserve", r);
    }
    c.within(
        "uavs.land_radius",
        u.land_radius,
        1.0,
        f64::MAX,
        "[1, inf) (a cell's diagonal step)",
    );
    let se = &s.sensing;
    c.within("sensing.r_uav", se.r_uav, 1.0, 1000.0, "[1, 1000]");
    c.positive("sensing.r_atk", se.r_atk);
    c.within("sensing.lambda_p", se.lambda_p, 0.0, 0.999, "[0, 0.999]");
    detection(&mut c, "sensing.detection", &se.detection, 1.0);
    c.within(
        "sensing.false_alarms",
        se.false_alarms,
        0.0,
        100.0,
        "[0, 100] per UAV-step",
    );
    if let Some(d) = &se.assumed_detection {
        if d.is_certain() {
            c.fail(
                "sensing.assumed_detection",
                "must be below 1 (constant(p) or quartic(p) with p <= 0.999): the search \
                 update multiplies P by 1 - pd, and a certain sensor would set ln P to -inf"
                    .into(),
            );
        } else {
            detection(&mut c, "sensing.assumed_detection", d, 0.999);
        }
    }
    if let Some(f) = se.assumed_false_alarms {
        c.within(
            "sensing.assumed_false_alarms",
            f,
            0.0,
            100.0,
            "[0, 100] per UAV-step",
        );
    }
    c.within(
        "sensing.contact_speed",
        se.contact_speed,
        f64::MIN_POSITIVE,
        MAX_TARGET_SPEED,
        "(0, 1000] cells/step",
    );
    let p = &s.pheromone;
    c.positive("pheromone.min", p.min);
    if c.finite("pheromone.max", p.max) && p.max <= p.min {
        c.fail(
            "pheromone.max",
            format!("must be > pheromone.min ({}), got {}", p.min, p.max),
        );
    }
    c.non_negative("pheromone.rise", p.rise);
    c.within("pheromone.lambda", p.lambda, 0.0, 0.999, "[0, 0.999]");
    if let Some(m) = s.apf.prior_attraction {
        c.positive("apf.prior_attraction", m);
    }
    let d = &s.decision;
    c.non_negative("decision.alpha", d.alpha);
    c.non_negative("decision.beta", d.beta);
    c.count("decision.lookahead", d.lookahead.into(), 1, 10_000);
    let pl = &s.planners;
    c.count("planners.horizon", pl.horizon.into(), 1, 6);
    if let Some(l) = pl.lane_spacing {
        c.positive("planners.lane_spacing", l);
    }
    c.within(
        "planners.clearance",
        pl.clearance,
        0.0,
        100.0,
        "[0, 100] cells",
    );
    let pr = &s.prior;
    c.count("prior.n_scan", pr.n_scan.into(), 1, 1000);
    c.within(
        "prior.tau_scan",
        pr.tau_scan,
        f64::MIN_POSITIVE,
        1e6,
        "(0, 1e6] steps",
    );
    c.within("prior.rho_mag", pr.rho_mag, 0.0, 0.99, "[0, 0.99]");
    c.positive("prior.sigma_min", pr.sigma_min);
    c.positive("prior.sigma_cross", pr.sigma_cross);
    c.within(
        "prior.position_noise",
        pr.position_noise,
        0.0,
        1e5,
        "[0, 1e5] cells",
    );
    c.within(
        "prior.heading_noise",
        pr.heading_noise,
        0.0,
        10.0,
        "[0, 10] radians",
    );
    c.within("prior.age", pr.age, 0.0, 1e6, "[0, 1e6] steps");
    c.within("prior.unsighted", pr.unsighted, 0.0, 1.0, "[0, 1]");
    motion(&mut c, &s.motion);
    comms(&mut c, s);
    let airports = airport_points(s);
    if airports.is_empty() {
        c.fail("airports", "must list at least one airport".into());
    }
    for (i, a) in airports.iter().enumerate() {
        if !(a.0.is_finite()
            && a.1.is_finite()
            && (0.0..=w).contains(&a.0)
            && (0.0..=h).contains(&a.1))
        {
            c.fail(
                &format!("airports[{i}]"),
                format!("airport {i} at {a:?} is outside the map [0, {w}] x [0, {h}]"),
            );
        }
    }
    match &s.world {
        WorldSource::Generated(g) => {
            c.count("world.targets", g.targets.into(), 0, 10_000);
            c.count("world.obstacles", g.obstacles.into(), 0, 10_000);
            c.range("world.target_radius", g.target_radius);
            c.range("world.target_speed", g.target_speed);
            if g.target_speed.1 > MAX_TARGET_SPEED {
                c.fail(
                    "world.target_speed",
                    format!(
                        "must be at most {MAX_TARGET_SPEED} cells/step, got {}",
                        g.target_speed.1
                    ),
                );
            }
            c.range("world.obstacle_radius", g.obstacle_radius);
            c.count("world.max_tries", g.max_tries.into(), 1, 1_000_000);
            if 2.0 * g.target_radius.0 >= w.min(h) {
                c.fail(
                    "world.target_radius",
                    format!(
                        "orbits of radius {} cannot fit a {w} x {h} map",
                        g.target_radius.0
                    ),
                );
            }
        }
        WorldSource::Explicit(e) => {
            for (i, t) in e.targets.iter().enumerate() {
                let path = format!("world.targets[{i}]");
                c.positive(&format!("{path}.radius"), t.radius.0.min(t.radius.1));
                c.within(
                    &format!("{path}.speed"),
                    t.speed,
                    f64::MIN_POSITIVE,
                    MAX_TARGET_SPEED,
                    "(0, 1000] cells/step",
                );
                c.finite(&format!("{path}.phase"), t.phase);
                let (cx, cy) = t.centre;
                if c.finite(&format!("{path}.centre"), cx)
                    && c.finite(&format!("{path}.centre"), cy)
                    && (cx - t.radius.0 < 0.0
                        || cx + t.radius.0 > w
                        || cy - t.radius.1 < 0.0
                        || cy + t.radius.1 > h)
                {
                    c.fail(
                        &format!("{path}.centre"),
                        format!("the orbit must lie inside the {w} x {h} map"),
                    );
                }
            }
            for (i, o) in e.obstacles.iter().enumerate() {
                let path = format!("world.obstacles[{i}]");
                c.positive(&format!("{path}.radius"), o.radius);
                c.finite(&format!("{path}.centre"), o.centre.0 + o.centre.1);
                for (j, a) in airports.iter().enumerate() {
                    let dist =
                        ((a.0 - o.centre.0).powi(2) + (a.1 - o.centre.1).powi(2)).sqrt() - o.radius;
                    if dist < u.r_safe {
                        c.fail(&format!("{path}.centre"), format!("the obstacle covers airport {j} at {a:?} (it must stay at least r_safe = {} from it)", u.r_safe));
                    }
                }
            }
        }
    }
    c.0
}

/// A detection model's probability: in (0, `max`].
fn detection(c: &mut Checker, path: &str, d: &Detection, max: f64) {
    match *d {
        Detection::Certain => {}
        Detection::Constant(p) | Detection::Quartic(p) => {
            if c.finite(path, p) && !(p > 0.0 && p <= max) {
                c.fail(
                    path,
                    format!("the probability of detection must be in (0, {max}], got {p}"),
                );
            }
        }
    }
}

/// The motion models.
fn motion(c: &mut Checker, models: &[MotionModel]) {
    if models.is_empty() {
        c.fail(
            "motion",
            "must list at least one motion model (orbit, random_waypoint(..), drift(..), \
             evasive(..))"
                .into(),
        );
    }
    for (i, m) in models.iter().enumerate() {
        let path = format!("motion[{i}]");
        match *m {
            MotionModel::Orbit => {}
            MotionModel::RandomWaypoint { region, .. } => c.within(
                &format!("{path}.region"),
                region,
                1.0,
                1e5,
                "[1, 1e5] cells",
            ),
            MotionModel::Drift { speed, noise } => {
                if c.finite(&format!("{path}.speed"), speed.0)
                    && c.finite(&format!("{path}.speed"), speed.1)
                    && !(0.0 <= speed.0 && speed.0 <= speed.1 && speed.1 <= MAX_TARGET_SPEED)
                {
                    c.fail(
                        &format!("{path}.speed"),
                        format!(
                            "must be (low, high) with 0 <= low <= high <= {MAX_TARGET_SPEED}, \
                             got {speed:?}"
                        ),
                    );
                }
                c.within(
                    &format!("{path}.noise"),
                    noise,
                    0.0,
                    100.0,
                    "[0, 100] cells",
                );
            }
            MotionModel::Evasive { radius, speed } => {
                c.positive(&format!("{path}.radius"), radius);
                c.within(
                    &format!("{path}.speed"),
                    speed,
                    f64::MIN_POSITIVE,
                    MAX_TARGET_SPEED,
                    "(0, 1000] cells/step",
                );
            }
        }
    }
}

/// Communication: a positive range, a loss probability, a delay; and per-UAV maps that fit.
fn comms(c: &mut Checker, s: &Scenario) {
    let cm = &s.comms;
    c.within("comms.loss", cm.loss, 0.0, 1.0, "[0, 1]");
    c.count("comms.delay", cm.delay.into(), 0, 10_000);
    match cm.range {
        None => {
            if cm.loss > 0.0 || cm.delay > 0 {
                c.fail(
                    "comms.range",
                    "comms.loss and comms.delay need a range: without one the swarm shares \
                     everything at once (the paper's)"
                        .into(),
                );
            }
        }
        Some(r) => {
            c.positive("comms.range", r);
            let cells = u64::from(s.map.width) * u64::from(s.map.height);
            let bytes = cells * u64::from(s.uavs.count) * PER_UAV_BYTES_PER_CELL;
            if bytes > MAX_PER_UAV_MAP_BYTES {
                c.fail(
                    "comms.range",
                    format!(
                        "with a range every UAV keeps its own maps ({PER_UAV_BYTES_PER_CELL} \
                         bytes a cell): {} UAVs x {cells} cells need {:.1} GB, more than the \
                         {} GB allowed; use fewer UAVs or a smaller map",
                        s.uavs.count,
                        bytes as f64 / 1e9,
                        MAX_PER_UAV_MAP_BYTES >> 30
                    ),
                );
            }
        }
    }
}

/// The airports of a scenario as points (corners resolved against the map).
pub fn airport_points(s: &Scenario) -> Vec<(f64, f64)> {
    let (w, h) = (s.map.width as f64, s.map.height as f64);
    match &s.airports {
        Airports::Corners => vec![
            (0.5, 0.5),
            (w - 0.5, 0.5),
            (w - 0.5, h - 0.5),
            (0.5, h - 0.5),
        ],
        Airports::At(v) => v.clone(),
    }
}

/// Find where a field path is written in RON text: each segment's `name:` in turn.
pub fn locate(text: &str, path: &str) -> Option<(usize, usize)> {
    let mut from = 0;
    let mut found = None;
    for seg in path.split('.') {
        let (name, index) = match seg.split_once('[') {
            Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (seg, None),
        };
        let mut at = None;
        let mut search = from;
        while let Some(i) = text[search..].find(name) {
            let i = search + i;
            let before = text[..i].chars().next_back();
            let after = text[i + name.len()..].trim_start();
            let ident_before = before.is_some_and(|ch| ch.is_alphanumeric() || ch == '_');
            if !ident_before && after.starts_with(':') {
                at = Some(i);
                break;
            }
            search = i + name.len();
        }
        match at {
            Some(i) => {
                from = i + name.len();
                found = Some(i);
                if let Some(k) = index {
                    // Step to the k-th entry of the list: the k-th '(' one level inside its '['.
                    let entry = nth_entry(&text[from..], k)?;
                    from += entry;
                    found = Some(from);
                }
            }
            None if found.is_some() => continue,
            None => return None,
        }
    }
    let i = found?;
    let line = text[..i].matches('\n').count() + 1;
    let col = i - text[..i].rfind('\n').map_or(0, |n| n + 1) + 1;
    Some((line, col))
}

/// Byte offset of the `k`-th entry of the first RON list in `text`.
fn nth_entry(text: &str, k: usize) -> Option<usize> {
    let open = text.find('[')?;
    let (mut depth, mut seen) = (0i32, 0usize);
    for (i, ch) in text[open..].char_indices() {
        match ch {
            '[' | '(' => {
                if depth == 1 && ch == '(' {
                    if seen == k {
                        return Some(open + i);
                    }
                    seen += 1;
                }
                depth += 1;
            }
            ']' | ')' => {
                depth -= 1;
                if depth == 0 {
                    return None;
                }
            }
            _ => {}
        }
    }
    None
}
