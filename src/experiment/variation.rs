//! What differs between the worlds of a batch over an explicit world.
//!
//! A scenario that lists its targets and obstacles (`world: explicit(...)`) is the same world
//! whatever the seed: a batch of it is N runs of that one world, not N Monte Carlo worlds.
//! What a world seed still draws there ([`crate::seeds`]): each UAV's decision stream (the
//! ACO-APF roulette, the random walk), the sensor's detections and false alarms, the sightings'
//! noise, which targets were never sighted, the random target motions, and which exchanges are
//! lost. Those the scenario leaves at the paper's values draw nothing; a method whose planner
//! draws nothing either flies the same mission in every run ([`ExplicitWorld::identical`]).

use super::batch::RunRow;
use crate::scenario::{MotionModel, Params, Scenario, WorldSource};
use serde::{Deserialize, Serialize};

/// `explicit_world` of a batch's `summary.json`: present only for a scenario that lists its
/// world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExplicitWorld {
    /// What the runs' seeds vary, as a sentence.
    pub note: String,
    /// The random streams a run's seed still draws, in words.
    pub varies: Vec<String>,
    /// The methods whose runs were all the same mission (every row alike but its world and
    /// seed).
    pub identical: Vec<String>,
}

/// The random streams of a run of `s` that its seed draws when the world is the scenario's
/// own: always the UAVs' decision streams, and those of the relaxed assumptions it sets.
pub fn seeded_streams(s: &Scenario) -> Vec<String> {
    let p = Params::from_scenario(s);
    let mut v = vec![
        "the UAVs' random decision streams (the ACO-APF roulette, the random walk)".to_string(),
    ];
    if !p.detection.is_certain() {
        v.push("the sensor's detections".into());
    }
    if p.false_alarms > 0.0 {
        v.push("the false alarms".into());
    }
    if p.position_noise > 0.0 || p.heading_noise > 0.0 {
        v.push("the sightings' noise".into());
    }
    if p.unsighted > 0.0 {
        v.push("which targets were never sighted".into());
    }
    let random_motion = p.motion.iter().any(|m| {
        matches!(
            m,
            MotionModel::Drift { .. } | MotionModel::RandomWaypoint { .. }
        )
    });
    if random_motion {
        v.push("the targets' random motion (and so their sightings)".into());
    }
    if p.comm_range.is_some() && p.comm_loss > 0.0 {
        v.push("which exchanges are lost".into());
    }
    v
}

/// The note of a batch of `s` over `rows`, or `None` when its worlds are generated.
pub fn explicit_world(s: &Scenario, rows: &[RunRow], methods: &[String]) -> Option<ExplicitWorld> {
    if !matches!(s.world, WorldSource::Explicit(_)) {
        return None;
    }
    let varies = seeded_streams(s);
    let identical: Vec<String> = methods
        .iter()
        .filter(|m| {
            let mut mine = rows.iter().filter(|r| &r.method == *m).map(|r| RunRow {
                world: 0,
                world_seed: 0,
                ..r.clone()
            });
            match mine.next() {
                Some(first) => mine.all(|r| r == first),
                None => false,
            }
        })
        .cloned()
        .collect();
    let runs = rows
        .iter()
        .map(|r| r.world)
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    let mut note = format!(
        "the scenario lists its world (world: explicit), so the {runs} runs fly the same targets \
         and obstacles; what their seeds vary is {}",
        join(&varies)
    );
    if !identical.is_empty() && runs > 1 {
        note.push_str(&format!(
            "; {} flew the same mission in every run",
            join(&identical)
        ));
    }
    note.push_str(". Its intervals are over those draws, not over worlds.");
    Some(ExplicitWorld {
        note,
        varies,
        identical,
    })
}

/// "a", "a and b", "a, b and c".
fn join(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_streams_named_are_those_the_scenario_draws() {
        let mut s = Scenario::builtin("small").unwrap();
        assert_eq!(seeded_streams(&s).len(), 1, "{:?}", seeded_streams(&s));
        s.sensing.detection = crate::scenario::Detection::Constant(0.5);
        s.sensing.false_alarms = 0.01;
        let v = seeded_streams(&s);
        assert!(
            v.iter().any(|x| x.contains("detections")) && v.iter().any(|x| x.contains("false")),
            "{v:?}"
        );
        assert!(!v.iter().any(|x| x.contains("sightings")), "{v:?}");
        // A generated world gets no note: its worlds differ.
        let paper = Scenario::builtin("paper").unwrap();
        assert!(explicit_world(&paper, &[], &[]).is_none());
    }

    #[test]
    fn lists_read_as_a_sentence() {
        let s = |v: &[&str]| join(&v.iter().map(|x| x.to_string()).collect::<Vec<_>>());
        assert_eq!(s(&["a"]), "a");
        assert_eq!(s(&["a", "b"]), "a and b");
        assert_eq!(s(&["a", "b", "c"]), "a, b and c");
    }
}
