//! The built-in methods: one type that knows each method's registry name (what the CLI,
//! the CSVs and the manifests say), the name the paper's tables print, and the training
//! preset of the learned ones.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;
use trinav_nav::presets::{preset, Preset};

/// A built-in method of the registry ([`crate::registry`]).
///
/// Its [`Display`](fmt::Display), [`FromStr`] and serde forms are the registry name
/// (`ppo-standard`); [`MethodId::table_name`] is the paper's (`PPO-WithMap-NoSshape`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(into = "&'static str", try_from = "String")]
pub enum MethodId {
    /// PPO without the grid map and without S-shape movement (10 inputs).
    PpoNoMap,
    /// PPO without the grid map, S-shape movement at execution.
    PpoNoMapSshape,
    /// PPO with the grid map, no S-shape: the paper's standard method.
    PpoStandard,
    /// PPO with the grid map and S-shape movement: the paper's enhanced method.
    PpoEnhanced,
    /// Policy of the `trinav-avoid` preset (beyond the paper).
    PpoAvoid,
    /// Policy of the `trinav-lab` preset: the paper's lab room (beyond the paper).
    PpoLab,
    /// The paper's standard method (same actor and state) trained with the oracle
    /// imitation term (`paper-standard-dagger`).
    PpoStandardDagger,
    /// The same policy flown with S-shape movement, as the paper's enhanced method.
    PpoEnhancedDagger,
    /// The paper's no-map method (same actor and state) trained over the world families
    /// (`paper-nomap-mix`).
    PpoNoMapMix,
    /// The paper's no-map S-shape method trained over the world families
    /// (`paper-nomap-sshape-mix`).
    PpoNoMapSshapeMix,
    /// Policy of the `trinav` preset: the best-effort learned planner (beyond the paper).
    PpoTrinav,
    /// Model-predictive control (PANOC).
    Mpc,
    /// Dynamic window approach.
    Dwa,
    /// Artificial potential field.
    Apf,
    /// Sees every obstacle (an upper bound, not in the paper).
    Oracle,
    /// Sees the obstacles its beams have returned, whole and in motion (a bound on what
    /// the three beams show, not in the paper).
    OracleSeen,
    /// Sees the obstacles its beams have returned, whole but standing still where each
    /// was last returned (what knowing their motion is worth, against `OracleSeen`).
    OracleSeenStill,
    /// The oracle's search over the moving discs a particle filter tracks from the
    /// readings alone (beyond the paper; a sensing planner).
    TrackSearch,
    /// Steers at the target, blind (a reference).
    Goal,
}

use MethodId as M;

impl MethodId {
    /// Every built-in method, learned ones first in the paper's table order.
    pub const ALL: [MethodId; 19] = [
        M::PpoNoMap,
        M::PpoNoMapSshape,
        M::PpoStandard,
        M::PpoEnhanced,
        M::PpoAvoid,
        M::PpoLab,
        M::PpoStandardDagger,
        M::PpoEnhancedDagger,
        M::PpoNoMapMix,
        M::PpoNoMapSshapeMix,
        M::PpoTrinav,
        M::Mpc,
        M::Dwa,
        M::Apf,
        M::Oracle,
        M::OracleSeen,
        M::OracleSeenStill,
        M::TrackSearch,
        M::Goal,
    ];

    /// The four learned methods of the paper, in its table order.
    pub const PAPER_LEARNED: [MethodId; 4] = [M::PpoNoMap, M::PpoNoMapSshape, M::PpoStandard, M::PpoEnhanced];

    /// The five methods of the paper's comparison tables, in its row order.
    pub const PAPER: [MethodId; 5] = [M::PpoNoMap, M::PpoNoMapSshape, M::PpoStandard, M::PpoEnhanced, M::Mpc];

    /// The registry name: `ppo-standard`, `mpc`, ...
    pub const fn name(self) -> &'static str {
        match self {
            M::PpoNoMap => "ppo-nomap",
            M::PpoNoMapSshape => "ppo-nomap-sshape",
            M::PpoStandard => "ppo-standard",
            M::PpoEnhanced => "ppo-enhanced",
            M::PpoAvoid => "ppo-avoid",
            M::PpoLab => "ppo-lab",
            M::PpoStandardDagger => "ppo-standard-dagger",
            M::PpoEnhancedDagger => "ppo-enhanced-dagger",
            M::PpoNoMapMix => "ppo-nomap-mix",
            M::PpoNoMapSshapeMix => "ppo-nomap-sshape-mix",
            M::PpoTrinav => "ppo-trinav",
            M::Mpc => "mpc",
            M::Dwa => "dwa",
            M::Apf => "apf",
            M::Oracle => "oracle",
            M::OracleSeen => "oracle-seen",
            M::OracleSeenStill => "oracle-seen-still",
            M::TrackSearch => "track-search",
            M::Goal => "goal",
        }
    }

    /// The name in tables: the paper's for its five methods (`PPO-WithMap-NoSshape`), a
    /// descriptive one for the others.
    pub const fn table_name(self) -> &'static str {
        match self {
            M::PpoNoMap => "PPO-NoMap-NoSshape",
            M::PpoNoMapSshape => "PPO-NoMap-WithSshape",
            M::PpoStandard => "PPO-WithMap-NoSshape",
            M::PpoEnhanced => "PPO-WithMap-WithSshape",
            M::PpoAvoid => "PPO-Avoid (beyond the paper)",
            M::PpoLab => "PPO-Lab (beyond the paper)",
            M::PpoStandardDagger => "PPO-WithMap-NoSshape, DAgger-PPO",
            M::PpoEnhancedDagger => "PPO-WithMap-WithSshape, DAgger-PPO",
            M::PpoNoMapMix => "PPO-NoMap-NoSshape, over the families",
            M::PpoNoMapSshapeMix => "PPO-NoMap-WithSshape, over the families",
            M::PpoTrinav => "PPO-TriNav (beyond the paper)",
            M::Mpc => "MPC",
            M::Dwa => "DWA",
            M::Apf => "APF",
            M::Oracle => "Oracle",
            M::OracleSeen => "Oracle, seen obstacles only",
            M::OracleSeenStill => "Oracle, seen obstacles standing still",
            M::TrackSearch => "Search on tracked discs (beyond the paper)",
            M::Goal => "Goal (blind)",
        }
    }

    /// The training preset of a learned method (its shipped policy is
    /// `<policies>/<preset>/`); `None` for the classical planners.
    pub const fn preset_name(self) -> Option<&'static str> {
        Some(match self {
            M::PpoNoMap => "paper-nomap",
            M::PpoNoMapSshape => "paper-nomap-sshape",
            M::PpoStandard => "paper-standard",
            M::PpoEnhanced => "paper-enhanced",
            M::PpoAvoid => "trinav-avoid",
            M::PpoLab => "trinav-lab",
            M::PpoStandardDagger => "paper-standard-dagger",
            M::PpoEnhancedDagger => "paper-enhanced-dagger",
            M::PpoNoMapMix => "paper-nomap-mix",
            M::PpoNoMapSshapeMix => "paper-nomap-sshape-mix",
            M::PpoTrinav => "trinav",
            _ => return None,
        })
    }

    /// The training preset of a learned method.
    pub fn preset(self) -> Option<Preset> {
        self.preset_name().and_then(preset)
    }

    /// Whether the method runs a trained policy.
    pub const fn is_learned(self) -> bool {
        self.preset_name().is_some()
    }

    /// Whether the paper's comparison tables have this method.
    pub fn in_paper(self) -> bool {
        Self::PAPER.contains(&self)
    }

    /// The method a paper table names, case-insensitively: the paper's names, its
    /// `PPO-NoGrid-WithSshape` spelling of the no-map S-shape method, `standard`,
    /// `enhanced` and `mpc`; `None` for a method the paper does not have.
    pub fn from_paper_name(name: &str) -> Option<MethodId> {
        let n = name.trim().to_ascii_lowercase().replace('_', "-");
        let n = n.replace("nogrid", "nomap").replace("withgrid", "withmap");
        match n.as_str() {
            "standard" => Some(M::PpoStandard),
            "enhanced" => Some(M::PpoEnhanced),
            _ => Self::PAPER.into_iter().find(|m| m.table_name().to_ascii_lowercase() == n),
        }
    }

    /// The table name of any method string: a built-in's [`MethodId::table_name`], any
    /// other method (`policy:DIR`, `mpc+fence`) as written.
    pub fn table_name_of(method: &str) -> &str {
        match method.parse::<MethodId>() {
            Ok(m) => m.table_name(),
            Err(_) => method,
        }
    }

    /// The built-in method a method string names, if it is one.
    pub fn of(method: &str) -> Option<MethodId> {
        method.parse().ok()
    }
}

impl fmt::Display for MethodId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is not a built-in method.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown method `{name}`; expected one of {}", MethodId::ALL.map(MethodId::name).join(", "))]
pub struct UnknownMethod {
    /// The name given.
    pub name: String,
}

impl FromStr for MethodId {
    type Err = UnknownMethod;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL.into_iter().find(|m| m.name() == s).ok_or_else(|| UnknownMethod { name: s.to_string() })
    }
}

impl From<MethodId> for &'static str {
    fn from(m: MethodId) -> Self {
        m.name()
    }
}

impl TryFrom<String> for MethodId {
    type Error = UnknownMethod;

    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for m in MethodId::ALL {
            assert_eq!(m.name().parse::<MethodId>(), Ok(m));
            assert_eq!(m.to_string(), m.name());
            let json = serde_json::to_string(&m).unwrap();
            assert_eq!(json, format!("\"{}\"", m.name()));
            assert_eq!(serde_json::from_str::<MethodId>(&json).unwrap(), m);
        }
        let e = "rrt".parse::<MethodId>().unwrap_err().to_string();
        assert!(e.contains("unknown method `rrt`") && e.contains("ppo-standard, ppo-enhanced"), "{e}");
    }

    #[test]
    fn paper_names_normalise() {
        assert_eq!(MethodId::from_paper_name("PPO-NoGrid-WithSshape"), Some(M::PpoNoMapSshape));
        assert_eq!(MethodId::from_paper_name("ppo_withmap_withsshape"), Some(M::PpoEnhanced));
        assert_eq!(MethodId::from_paper_name("standard"), Some(M::PpoStandard));
        assert_eq!(MethodId::from_paper_name("dwa"), None);
        for m in MethodId::PAPER {
            assert_eq!(MethodId::from_paper_name(m.table_name()), Some(m));
        }
        assert_eq!(MethodId::table_name_of("ppo-enhanced"), "PPO-WithMap-WithSshape");
        assert_eq!(MethodId::table_name_of("mpc+fence"), "mpc+fence");
    }

    #[test]
    fn every_learned_method_has_a_built_in_preset() {
        for m in MethodId::ALL {
            assert_eq!(m.is_learned(), m.preset().is_some(), "{m}");
        }
        assert_eq!(M::PpoEnhanced.preset().unwrap().name, "paper-enhanced");
        assert!(!M::Mpc.is_learned() && M::Mpc.in_paper() && !M::Oracle.in_paper());
    }
}
