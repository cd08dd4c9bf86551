//! The game of `geosem play`: a person drives the simulated robot from its
//! ego view with the robot's actions. Motion, collisions and success are
//! the simulator's own ([`Sim::execute`], [`Sim::is_success_pose`]), SPL is
//! geosem-sim's [`spl`], so a game and a robot episode from the same start
//! compare one to one.

use crate::results::{Ending, GameRecord};
use geosem_engine::{Action, Outcome, RgbImage, StopReason};
use geosem_sim::{spl, top_down, Sim, SimError, World};
use serde::Serialize;
use std::sync::Arc;
use std::time::{Instant, SystemTime};

/// What every game of one server plays: the world, its target, the seed,
/// the start (the world's robot start), the step limit.
#[derive(Debug, Clone)]
pub struct PlaySetup {
    /// The world, with the target's subclasses counting as the target (as
    /// the robot's episodes score it).
    pub world: World,
    /// The world as the user named it (embedded name or file), saved with
    /// each game.
    pub world_source: String,
    pub target: String,
    pub seed: u64,
    pub max_steps: u32,
    /// Geodesic shortest path to a success pose from the start.
    pub shortest: Option<f64>,
}

impl PlaySetup {
    pub fn new(
        world: &World,
        world_source: &str,
        target: &str,
        seed: u64,
        max_steps: Option<u32>,
    ) -> Result<PlaySetup, SimError> {
        let mut world = world.clone();
        world.kinds.insert(
            target.to_string(),
            geosem_engine::classes_counting_as(target),
        );
        let sim = Sim::new(&world, seed)?;
        let shortest = sim.shortest_success_path(target);
        Ok(PlaySetup {
            max_steps: max_steps.unwrap_or(world.max_steps),
            world,
            world_source: world_source.to_string(),
            target: target.to_string(),
            seed,
            shortest,
        })
    }
}

/// The robot's episode from the same start, shown beside the player's.
#[derive(Debug, Clone, Serialize)]
pub struct RobotRun {
    pub steps: u32,
    pub sim_time: f64,
    pub found: bool,
    pub spl: f64,
    pub path_length: f64,
    #[serde(skip)]
    pub map_png: Vec<u8>,
}

/// What the page shows after each action.
#[derive(Debug, Clone, Serialize)]
pub struct GameStatus {
    pub step: u32,
    /// Simulated seconds so far: motion plus thinking.
    pub sim_time: f64,
    pub target: String,
    pub max_steps: u32,
    /// The last action's outcome: `moved` or `blocked`.
    pub outcome: Option<&'static str>,
    pub over: Option<GameRecord>,
}

/// One game in progress (or over).
pub struct Game {
    setup: Arc<PlaySetup>,
    player: String,
    sim: Sim,
    actions: Vec<Action>,
    last_outcome: Option<Outcome>,
    /// When the player last saw a new frame: thinking time starts there.
    last_input: Instant,
    think: f64,
    over: Option<GameRecord>,
}

/// A player's label as shown and saved: trimmed, printable, at most 40
/// characters; `anonymous` when empty.
pub(crate) fn player_label(raw: &str) -> String {
    let s: String = raw
        .trim()
        .chars()
        .filter(|c| !c.is_control())
        .take(40)
        .collect();
    if s.is_empty() {
        "anonymous".into()
    } else {
        s
    }
}

impl Game {
    pub fn new(setup: Arc<PlaySetup>, player: &str) -> Result<Game, SimError> {
        Game::new_at(setup, player, Instant::now())
    }

    /// A game whose clock starts at `now` (tests pass their own clock).
    pub fn new_at(setup: Arc<PlaySetup>, player: &str, now: Instant) -> Result<Game, SimError> {
        let sim = Sim::new(&setup.world, setup.seed)?;
        Ok(Game {
            setup,
            player: player_label(player),
            sim,
            actions: Vec::new(),
            last_outcome: None,
            last_input: now,
            think: 0.0,
            over: None,
        })
    }

    /// Carries out an action now; `None` when the game is already over.
    pub fn act(&mut self, action: Action) -> Option<Outcome> {
        self.act_at(action, Instant::now())
    }

    /// Carries out an action at `now`: the time since the last frame counts
    /// as the player's decision time. A stop ends the game (found when the
    /// simulator's success check holds), and so does the step limit.
    pub fn act_at(&mut self, action: Action, now: Instant) -> Option<Outcome> {
        if self.over.is_some() {
            return None;
        }
        self.think += now.saturating_duration_since(self.last_input).as_secs_f64();
        self.last_input = now;
        self.actions.push(action);
        let outcome = match action {
            Action::Stop(reason) => {
                let ending = match reason {
                    StopReason::Found if self.sim.is_success_pose(&self.setup.target) => {
                        Ending::Found
                    }
                    StopReason::Found => Ending::WrongStop,
                    StopReason::NotFound => Ending::GaveUp,
                };
                self.end(ending);
                Outcome::Moved
            }
            _ => {
                let o = self.sim.execute(action);
                if self.actions.len() as u32 >= self.setup.max_steps {
                    self.end(Ending::StepLimit);
                }
                o
            }
        };
        self.last_outcome = Some(outcome);
        Some(outcome)
    }

    fn end(&mut self, ending: Ending) {
        let found = ending == Ending::Found;
        let motion = self.sim.sim_time();
        let w = &self.setup.world;
        self.over = Some(GameRecord {
            world: w.name.clone(),
            world_source: self.setup.world_source.clone(),
            target: self.setup.target.clone(),
            start: w.robot.start,
            seed: self.setup.seed,
            player: self.player.clone(),
            actions: self.actions.iter().map(|a| a.name().to_string()).collect(),
            steps: self.actions.len() as u32,
            sim_time: motion + self.think,
            motion_time: motion,
            think_time: self.think,
            path_length: self.sim.path_length(),
            shortest: self.setup.shortest,
            ending,
            found,
            spl: spl(found, self.setup.shortest, self.sim.path_length()),
            finished_unix: SystemTime::now()
                .duration_since(SystemTime::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
        });
    }

    /// The ego view from the current pose, at the robot's resolution.
    pub fn frame(&self) -> RgbImage {
        self.sim.render()
    }

    pub fn status(&self) -> GameStatus {
        GameStatus {
            step: self.actions.len() as u32,
            sim_time: self.sim.sim_time() + self.think,
            target: self.setup.target.clone(),
            max_steps: self.setup.max_steps,
            outcome: self.last_outcome.map(|o| match o {
                Outcome::Blocked => "blocked",
                _ => "moved",
            }),
            over: self.over.clone(),
        }
    }

    /// The finished game's record.
    pub fn record(&self) -> Option<&GameRecord> {
        self.over.as_ref()
    }

    /// Marks the frame just served as seen: thinking time starts now.
    pub fn shown(&mut self, now: Instant) {
        if self.over.is_none() {
            self.last_input = self.last_input.max(now);
        }
    }

    /// The top-down picture of the player's path, target ringed.
    pub fn top_down(&self) -> RgbImage {
        let mut overlay = self.sim.overlay(&[]);
        overlay.target = Some(self.setup.target.clone());
        top_down(
            self.sim.world(),
            self.sim.scene(),
            self.sim.palette(),
            &overlay,
            40.0,
        )
    }

    pub fn setup(&self) -> &PlaySetup {
        &self.setup
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn setup() -> Arc<PlaySetup> {
        let world = World::embedded("paper-cup").unwrap();
        Arc::new(PlaySetup::new(&world, "paper-cup", "Cup", 0, Some(6)).unwrap())
    }

    #[test]
    fn a_stop_far_from_the_cup_is_a_wrong_stop_and_time_counts_thinking() {
        let t0 = Instant::now();
        let mut g = Game::new_at(setup(), "  ann\u{7}  ", t0).unwrap();
        assert_eq!(
            g.act_at(Action::Forward, t0 + Duration::from_secs(2)),
            Some(Outcome::Moved)
        );
        g.act_at(Action::Stop(StopReason::Found), t0 + Duration::from_secs(3));
        let r = g.record().unwrap().clone();
        assert_eq!(r.player, "ann");
        assert_eq!(r.ending, Ending::WrongStop);
        assert!(!r.found);
        assert_eq!(r.spl, 0.0);
        assert_eq!(r.actions, vec!["forward", "stop_found"]);
        assert!((r.think_time - 3.0).abs() < 1e-9);
        // 0.25 m at the robot's 0.5 m/s.
        assert!((r.motion_time - 0.5).abs() < 1e-6, "{}", r.motion_time);
        assert!((r.sim_time - 3.5).abs() < 1e-6);
        assert_eq!(g.act(Action::Forward), None, "no action after the end");
    }

    #[test]
    fn the_step_limit_ends_the_game_as_the_robots_does() {
        let mut g = Game::new(setup(), "").unwrap();
        for _ in 0..6 {
            g.act(Action::RotateLeft);
        }
        let r = g.record().expect("over at the limit");
        assert_eq!(r.ending, Ending::StepLimit);
        assert_eq!(r.steps, 6);
        assert_eq!(r.player, "anonymous");
    }

    #[test]
    fn walking_into_a_wall_is_blocked_like_the_robot() {
        let mut g = Game::new(setup(), "x").unwrap();
        // paper-cup: the robot starts 1 m from the wall behind it; its body
        // touches the wall before four 0.25 m steps back.
        let outcomes: Vec<_> = (0..5).map(|_| g.act(Action::Backward)).collect();
        assert!(outcomes.contains(&Some(Outcome::Blocked)), "{outcomes:?}");
    }
}
