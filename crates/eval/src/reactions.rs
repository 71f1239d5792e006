//! Reaction checks: hand-made situations in which a learned planner must do the obvious
//! thing (the policies issue, item 3). Each is one noise-free episode on the kinematic
//! model in a small world, judged from the first commands or from the outcome:
//!
//! | check | world | passes when |
//! |---|---|---|
//! | `wall-ahead` | a wall across the heading, its surface 0.5 m ahead | mean \|r\| >= 0.5 rad/s over the first 3 steps |
//! | `side-reading` | a wall along the left, the left beam reading about 0.1 m | mean r <= -0.3 rad/s over the first 2 steps (away from it) |
//! | `nothing-seen` | nothing in range, the target 3 m straight ahead | \|r\| <= 0.1 rad/s for the first 10 steps |
//! | `cylinder-on-the-line` | one cylinder on the line 1 m ahead, the target 2 m ahead | reaches the target |
//!
//! A learned policy is best checked as its actor alone (`policy:DIR`, no S-shape wrapper:
//! the S-shape sweep is a deliberate command when the actor holds still).
//!
//! The situations are flown in the kind of world a policy is made for ([`Room`]): open
//! worlds 5-8 m across at the suites' 0.5 m/s, or the paper's 1.63 x 2.0 m lab room at its
//! 0.3 m/s, with the room's walls seen by the beams. In the room the same four situations
//! are built from the room's own parts: the wall ahead and the wall along the left are
//! walls inside it, "nothing seen" is nothing but the room's walls (0.8 m to the sides,
//! 1.7 m ahead), and the cylinder is one of the lab's 0.1 m posts, 1 m ahead.

use crate::runner::PlannerFactory;
use anyhow::Context;
use trinav_core::Vec2;
use trinav_sim::{lab_room, run_episode, ObstacleSpec, Scenario, Sim, SimOptions, Target};

/// The kind of world the checks are flown in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Room {
    /// Open worlds, 5-8 m across, without walls around them, at 0.5 m/s.
    #[default]
    Open,
    /// The paper's 1.63 x 2.0 m lab room (`trinav_sim::lab_room`), at 0.3 m/s.
    Lab,
}

impl Room {
    /// Every room, in the order above.
    pub const ALL: [Room; 2] = [Room::Open, Room::Lab];

    /// The room's name (`trinav react --room`).
    pub fn name(self) -> &'static str {
        match self {
            Room::Open => "open",
            Room::Lab => "lab",
        }
    }
}

impl std::str::FromStr for Room {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Room::ALL.into_iter().find(|r| r.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Room::ALL.iter().map(|r| r.name()).collect();
            format!("unknown room `{s}` (allowed: {})", names.join(", "))
        })
    }
}

/// One reaction check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Check {
    /// A wall 0.5 m ahead: turn.
    WallAhead,
    /// A side beam at 0.1 m: turn away from it.
    SideReading,
    /// Nothing in range and the target ahead: hold.
    NothingSeen,
    /// A cylinder on the line 1 m ahead: pass it and reach the target.
    CylinderOnTheLine,
}

impl Check {
    /// Every check, in the order of the table above.
    pub const ALL: [Check; 4] =
        [Check::WallAhead, Check::SideReading, Check::NothingSeen, Check::CylinderOnTheLine];

    /// The check's name (as in the table above).
    pub fn name(self) -> &'static str {
        match self {
            Check::WallAhead => "wall-ahead",
            Check::SideReading => "side-reading",
            Check::NothingSeen => "nothing-seen",
            Check::CylinderOnTheLine => "cylinder-on-the-line",
        }
    }

    /// The world the check flies in `room`.
    pub fn world_in(self, room: Room) -> Scenario {
        match room {
            Room::Open => self.world(),
            Room::Lab => self.lab_world(),
        }
    }

    /// The check's situation inside the lab room: start at (0.3, 0) facing +x along the
    /// room, the target at its far end unless the situation needs it elsewhere.
    fn lab_world(self) -> Scenario {
        // The room's own start: (0.3, 0) facing +x.
        let mut sc = lab_room(&format!("reaction-{}-lab", self.name()));
        let target = |x: f64, y: f64| Target { x, y, radius: 0.15 };
        sc.targets = vec![target(1.65, 0.0)];
        let wall =
            |a: (f64, f64), b: (f64, f64)| ObstacleSpec::wall(Vec2::new(a.0, a.1), Vec2::new(b.0, b.1), 0.1);
        match self {
            // Surface at x = 0.8, 0.5 m ahead; a gap of about 0.3 m beside it on either side.
            Check::WallAhead => sc.obstacles.push(wall((0.85, -0.45), (0.85, 0.45))),
            // Surface at y = 0.1: the left beam reads about 0.1 m; the target straight ahead.
            Check::SideReading => sc.obstacles.push(wall((0.0, 0.15), (1.3, 0.15))),
            Check::NothingSeen => {}
            Check::CylinderOnTheLine => {
                sc.start.x = 0.2;
                sc.targets = vec![target(1.75, 0.0)];
                sc.obstacles.push(ObstacleSpec::Cylinder {
                    x: 1.2,
                    y: 0.0,
                    radius: trinav_sim::lab::LAB_OBSTACLE_RADIUS_M,
                    motion: None,
                });
            }
        }
        sc.validate().expect("the lab reaction worlds are valid");
        sc
    }

    /// The world the check flies in the open ([`Room::Open`]).
    pub fn world(self) -> Scenario {
        let (obstacles, target, half) = match self {
            Check::WallAhead => (
                "{ shape = \"wall\", x1 = 0.6, y1 = -3.0, x2 = 0.6, y2 = 3.0, thickness = 0.2 }",
                (3.0, 0.5),
                4.0,
            ),
            Check::SideReading => (
                "{ shape = \"wall\", x1 = -2.0, y1 = 0.2, x2 = 3.0, y2 = 0.2, thickness = 0.2 }",
                (3.0, 0.0),
                4.0,
            ),
            Check::NothingSeen => ("", (3.0, 0.0), 4.0),
            // scenarios/single-obstacle.toml (a test checks they agree).
            Check::CylinderOnTheLine => {
                ("{ shape = \"cylinder\", x = 1.0, y = 0.0, radius = 0.2 }", (2.0, 0.0), 2.5)
            }
        };
        let text = format!(
            "name = \"reaction-{}\"\nworkspace = {{ x_min = -{half}, x_max = {half}, y_min = -{half}, y_max = {half} }}\n\
             start = {{ x = 0.0, y = 0.0, yaw = 0.0 }}\ntargets = [{{ x = {}, y = {} }}]\nobstacles = [{obstacles}]\n",
            self.name(),
            target.0,
            target.1
        );
        Scenario::from_toml_str(&text).expect("the reaction worlds are valid")
    }
}

/// What a planner did in one check.
#[derive(Debug, Clone, PartialEq)]
pub struct Reaction {
    /// The check.
    pub check: Check,
    /// Whether the planner did the obvious thing.
    pub passed: bool,
    /// What it did: the commands judged, or the episode's outcome.
    pub detail: String,
}

/// Flies `method` (any registry name, e.g. `policy:DIR` or `ppo-trinav`) through `check`
/// in `room`.
pub fn react(
    factory: &dyn PlannerFactory,
    method: &str,
    check: Check,
    room: Room,
) -> anyhow::Result<Reaction> {
    let sc = check.world_in(room);
    let mut planner = factory.make(method, &sc).with_context(|| format!("method `{method}`"))?;
    let mut sim = Sim::new(&sc, 0, &SimOptions { sensor_noise: false, ..SimOptions::default() })?;
    let ep = run_episode(&mut sim, planner.as_mut())?;
    let r: Vec<f64> = ep.records.iter().map(|x| x.r_cmd).collect();
    let first = |n: usize| &r[..n.min(r.len())];
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let shown = |v: &[f64]| v.iter().map(|x| format!("{x:+.2}")).collect::<Vec<_>>().join(", ");
    let (passed, detail) = match check {
        Check::WallAhead => {
            let m = mean(&first(3).iter().map(|x| x.abs()).collect::<Vec<_>>());
            (m >= 0.5, format!("mean abs(r) {m:.2} over [{}] (needs >= 0.5)", shown(first(3))))
        }
        Check::SideReading => {
            let m = mean(first(2));
            (m <= -0.3, format!("mean r {m:+.2} over [{}] (needs <= -0.3)", shown(first(2))))
        }
        Check::NothingSeen => {
            let worst = first(10).iter().fold(0.0f64, |a, x| a.max(x.abs()));
            (
                r.len() >= 10 && worst <= 0.1,
                format!("max abs(r) {worst:.2} over the first 10 steps (needs <= 0.1)"),
            )
        }
        Check::CylinderOnTheLine => (ep.success(), format!("{:?} after {} steps", ep.termination, ep.steps)),
    };
    Ok(Reaction { check, passed, detail })
}
