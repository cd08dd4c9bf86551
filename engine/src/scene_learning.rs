//! The learner bridge: Algorithm 1's knowledge.updateRelations(objects, sa)
//! from the decisions' frames. A scene is what is seen from one location
//! (all headings looked at there), not one frame: the camera's narrow view
//! would make two objects of one room look rarely "together". Each scene
//! goes to the [`Learner`] worker, started at the first one, when the robot
//! leaves its location or learning is flushed.

use crate::engine::EngineError;
use crate::learner::Learner;
use geosem_knowledge::Knowledge;
use std::collections::{BTreeMap, HashSet};

/// The objects seen from one location: one scene for updateRelations.
#[derive(Debug, Clone, PartialEq)]
struct SeenHere {
    at: (i32, i32),
    /// Each class seen and its best confidence.
    objects: BTreeMap<String, f32>,
    zone: Option<String>,
}

/// The scene being collected and the worker the scenes go to.
pub(crate) struct SceneLearning {
    /// Object classes of the ontology outside `gs:Structure` (learning
    /// ignores anything else: doors and walls are in every zone and next to
    /// everything, and a detector may report labels the knowledge lacks).
    known_classes: HashSet<String>,
    /// The worker that writes scene evidence, started at the first scene.
    learner: Option<Learner>,
    /// What was seen from the current location so far.
    scene: Option<SeenHere>,
    /// A learning error found where it could not be returned, for the next
    /// [`SceneLearning::flush`].
    error: Option<EngineError>,
}

impl SceneLearning {
    pub(crate) fn new(known_classes: HashSet<String>) -> SceneLearning {
        SceneLearning {
            known_classes,
            learner: None,
            scene: None,
            error: None,
        }
    }

    /// A frame at `here` saw `objects` (class, confidence) in the believed
    /// `zone`: the scene of the last location is sent when this is another.
    pub(crate) fn observe(
        &mut self,
        here: (i32, i32),
        objects: &[(String, f32)],
        zone: Option<&str>,
        knowledge: &Knowledge,
    ) {
        if self.scene.as_ref().is_some_and(|sc| sc.at != here) {
            self.send_scene(knowledge);
        }
        let sc = self.scene.get_or_insert_with(|| SeenHere {
            at: here,
            objects: Default::default(),
            zone: None,
        });
        for (c, conf) in objects {
            if self.known_classes.contains(c.as_str()) {
                let e = sc.objects.entry(c.clone()).or_insert(0.0);
                *e = e.max(*conf);
            }
        }
        if let Some(z) = zone {
            sc.zone = Some(z.to_string());
        }
    }

    /// End the current scene and wait until the evidence of every scene is
    /// in `knowledge`'s store.
    pub(crate) fn flush(&mut self, knowledge: &Knowledge) -> Result<(), EngineError> {
        self.send_scene(knowledge);
        if let Some(e) = self.error.take() {
            // Found by an earlier flush that could not report it.
            let _ = self.learner.as_ref().map(Learner::flush);
            return Err(e);
        }
        match &self.learner {
            Some(l) => Ok(l.flush()?),
            None => Ok(()),
        }
    }

    /// Keep `e` for the next [`SceneLearning::flush`], which reports it.
    pub(crate) fn keep_error(&mut self, e: EngineError) {
        self.error = Some(e);
    }

    /// Send the current scene (one without known objects says nothing).
    fn send_scene(&mut self, knowledge: &Knowledge) {
        let Some(sc) = self.scene.take() else { return };
        if sc.objects.is_empty() {
            return;
        }
        let objects: Vec<(String, f32)> = sc.objects.into_iter().collect();
        self.learner
            .get_or_insert_with(|| Learner::start(knowledge.clone()))
            .scene(objects, sc.zone);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bridge() -> SceneLearning {
        SceneLearning::new(["Cup", "Table"].into_iter().map(String::from).collect())
    }

    fn objects(list: &[(&str, f32)]) -> Vec<(String, f32)> {
        list.iter().map(|(c, p)| (c.to_string(), *p)).collect()
    }

    fn scenes(k: &Knowledge) -> f64 {
        k.explain("Cup", "Table").unwrap().scenes
    }

    #[test]
    fn a_scene_is_what_one_location_saw_at_its_best_confidence() {
        let knowledge = Knowledge::embedded().unwrap();
        let mut b = bridge();
        b.observe(
            (0, 0),
            &objects(&[("Cup", 0.5), ("Table", 0.9)]),
            None,
            &knowledge,
        );
        b.observe(
            (0, 0),
            &objects(&[("Cup", 0.7), ("Xyzzy", 0.9)]),
            Some("Kitchen"),
            &knowledge,
        );
        b.observe((0, 0), &objects(&[("Cup", 0.6)]), None, &knowledge);
        let sc = b.scene.clone().unwrap();
        assert_eq!(sc.at, (0, 0));
        let seen: Vec<(&str, f32)> = sc.objects.iter().map(|(c, p)| (c.as_str(), *p)).collect();
        assert_eq!(seen, vec![("Cup", 0.7), ("Table", 0.9)]);
        assert_eq!(
            sc.zone.as_deref(),
            Some("Kitchen"),
            "a zone once believed stays"
        );
        assert!(
            b.learner.is_none(),
            "nothing sent before the robot moves on"
        );
    }

    #[test]
    fn one_scene_per_location_reaches_the_store() {
        let knowledge = Knowledge::embedded().unwrap();
        let before = scenes(&knowledge);
        let mut b = bridge();
        for at in [(0, 0), (0, 0), (0, 0), (1, 0), (1, 0)] {
            b.observe(
                at,
                &objects(&[("Cup", 0.8), ("Table", 0.8)]),
                None,
                &knowledge,
            );
        }
        b.flush(&knowledge).unwrap();
        assert_eq!(scenes(&knowledge), before + 2.0);
    }

    #[test]
    fn a_location_without_known_objects_sends_no_scene() {
        let knowledge = Knowledge::embedded().unwrap();
        let before = scenes(&knowledge);
        let mut b = bridge();
        b.observe((0, 0), &objects(&[("Xyzzy", 0.8)]), None, &knowledge);
        b.observe((1, 0), &[], None, &knowledge);
        b.flush(&knowledge).unwrap();
        assert!(b.learner.is_none(), "no worker for nothing");
        assert_eq!(scenes(&knowledge), before);
    }

    #[test]
    fn an_error_kept_for_later_is_reported_by_the_next_flush_once() {
        let knowledge = Knowledge::embedded().unwrap();
        let mut b = bridge();
        b.keep_error(EngineError::NoCandidate);
        assert!(matches!(b.flush(&knowledge), Err(EngineError::NoCandidate)));
        assert!(b.flush(&knowledge).is_ok());
    }
}
