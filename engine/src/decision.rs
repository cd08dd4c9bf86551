//! What a decision hands back: the action, the rule that chose it, and an
//! explanation a person (the CLI, the web view, the ROS status topic) can
//! read. The types are named so that other crates read fields, not tuple
//! positions.

use crate::facts::{AreaDetection, Candidate, Evaluation};
use crate::types::{Action, Pose};
use std::collections::HashMap;
use std::fmt;

/// A detection of the decided frame as the rules saw it.
#[derive(Debug, Clone, PartialEq)]
pub struct ExplainedDetection {
    pub class: String,
    /// Confidence in 0..1.
    pub confidence: f64,
    /// The scene area it is in (`left`, `middle`, `right`).
    pub area: String,
    /// The rules' relation probability of the class to the target (0 when
    /// the rules have none).
    pub rp: f64,
}

impl ExplainedDetection {
    /// How much the detection says about the target: confidence x RP.
    pub fn evidence(&self) -> f64 {
        self.confidence * self.rp
    }
}

/// The zone the robot believes it is in and P(target in it).
#[derive(Debug, Clone, PartialEq)]
pub struct ZoneBelief {
    pub zone: String,
    pub p: f64,
}

/// The explanation of a decision: the rule that chose it, the facts it
/// used, and the runners-up.
#[derive(Debug, Clone, PartialEq)]
pub struct Explanation {
    pub rule: String,
    pub priority: i64,
    pub because: String,
    /// Detections of this frame with their area and RP to the target.
    pub detections: Vec<ExplainedDetection>,
    /// The believed zone, if any, and P(target in it).
    pub zone: Option<ZoneBelief>,
    pub landmark: f64,
    pub pose: Pose,
    /// Other candidates, best first (at most three).
    pub runners_up: Vec<Candidate>,
    /// A plan step: which plan it belongs to.
    pub plan: Option<String>,
}

impl Explanation {
    /// The explanation of `winner` chosen by `eval` over `detections`, at
    /// `pose`, as a step of plan `plan` (none: a single action).
    pub(crate) fn of(
        winner: &Candidate,
        eval: &Evaluation,
        detections: &[AreaDetection],
        landmark: f64,
        pose: Pose,
        plan: Option<String>,
    ) -> Explanation {
        let rp: HashMap<&str, f64> = eval.program.rp.iter().map(|(c, r)| (*c, r.0)).collect();
        Explanation {
            rule: winner.rule.clone(),
            priority: winner.priority,
            because: winner.because.clone(),
            detections: detections
                .iter()
                .map(|d| ExplainedDetection {
                    class: d.class.clone(),
                    confidence: d.confidence,
                    area: d.area.clone(),
                    rp: rp.get(d.class.as_str()).copied().unwrap_or(0.0),
                })
                .collect(),
            zone: eval.program.zone_relation.first().map(|(z, p)| ZoneBelief {
                zone: z.to_string(),
                p: p.0,
            }),
            landmark,
            pose,
            runners_up: eval.candidates.iter().skip(1).take(3).cloned().collect(),
            plan,
        }
    }
}

/// The next action and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    pub action: Action,
    pub rule: String,
    pub why: Explanation,
}

impl fmt::Display for Decision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let w = &self.why;
        write!(f, "{:<14} [{}] {}", self.action.name(), w.rule, w.because)?;
        if let Some(z) = &w.zone {
            write!(f, "; zone {} (P {:.2})", z.zone, z.p)?;
        }
        if !w.detections.is_empty() {
            let objs: Vec<String> = w
                .detections
                .iter()
                .map(|d| format!("{} {:.2}@{} RP {:.2}", d.class, d.confidence, d.area, d.rp))
                .collect();
            write!(f, "; sees {}", objs.join(", "))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decision(zone: Option<ZoneBelief>, detections: Vec<ExplainedDetection>) -> Decision {
        Decision {
            action: Action::Forward,
            rule: "go_toward_related".into(),
            why: Explanation {
                rule: "go_toward_related".into(),
                priority: 50,
                because: "Table is related to Cup".into(),
                detections,
                zone,
                landmark: 0.0,
                pose: Pose {
                    x: 0,
                    y: 0,
                    heading: 0,
                },
                runners_up: Vec::new(),
                plan: None,
            },
        }
    }

    fn seen(class: &str, confidence: f64, area: &str, rp: f64) -> ExplainedDetection {
        ExplainedDetection {
            class: class.into(),
            confidence,
            area: area.into(),
            rp,
        }
    }

    #[test]
    fn a_decision_prints_action_rule_zone_and_detections_as_before() {
        let d = decision(
            Some(ZoneBelief {
                zone: "Kitchen".into(),
                p: 0.456,
            }),
            vec![
                seen("Table", 0.9, "middle", 0.7),
                seen("Chair", 0.333, "left", 0.0),
            ],
        );
        assert_eq!(
            d.to_string(),
            "forward        [go_toward_related] Table is related to Cup; zone Kitchen \
             (P 0.46); sees Table 0.90@middle RP 0.70, Chair 0.33@left RP 0.00"
        );
    }

    #[test]
    fn a_decision_without_zone_or_detections_prints_the_rule_alone() {
        let d = decision(None, Vec::new());
        assert_eq!(
            d.to_string(),
            "forward        [go_toward_related] Table is related to Cup"
        );
    }

    #[test]
    fn evidence_is_confidence_times_rp() {
        assert_eq!(seen("Table", 0.5, "left", 0.8).evidence(), 0.4);
        assert_eq!(seen("Table", 0.5, "left", 0.0).evidence(), 0.0);
    }
}
