//! One evaluated episode ([`EpisodeRow`]) and its line of `episodes.csv`: the format the
//! runner appends one complete line at a time and reads back on resume.

use crate::runner::{Instance, World};
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;
use trinav_sim::{Contact, Level, ObstacleKind, Suite, SuiteSize, Termination};

/// One evaluated episode: a row of the per-episode CSV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRow {
    /// Method (planner) name.
    pub method: String,
    /// The instance flown.
    pub instance: Instance,
    /// How the episode ended (`success`, `collision`, `exit` or `timeout` in the CSV).
    pub outcome: Termination,
    /// Control steps taken.
    pub steps: usize,
    /// Path length (m).
    pub path_length: f64,
    /// Mean distance to the nearest obstacle centre (m), the paper's convention; empty without obstacles.
    pub clearance: Option<f64>,
    /// Mean distance to the nearest obstacle surface (m); empty without obstacles.
    pub clearance_surface: Option<f64>,
    /// Smoothness (rad, sum of heading changes between motion vectors).
    pub smoothness: f64,
    /// Mean planning time per step (ms).
    pub plan_time_ms: f64,
    /// Electrical energy (J).
    pub energy_j: f64,
    /// What a collision was with (collisions only).
    pub contact: Option<Contact>,
}

impl EpisodeRow {
    pub(crate) fn key(&self) -> (String, Instance) {
        (self.method.clone(), self.instance.clone())
    }
}

/// Reads the rows already in `path`, dropping a torn last line; rewrites the file
/// atomically if one was dropped.
pub fn read_rows(path: &Path) -> Result<Vec<EpisodeRow>> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    if let Some(first) = text.lines().next() {
        anyhow::ensure!(
            first == EpisodeRow::header().trim_end(),
            "{}: the header is not this version's (`{}`); it was written by another trinav version. \
             Move it away or choose another --out to start afresh",
            path.display(),
            EpisodeRow::header().trim_end()
        );
    }
    let mut rows = Vec::new();
    let mut torn = false;
    let mut rdr = csv_lite::Reader::new(&text);
    while let Some(rec) = rdr.next_record() {
        match rec.and_then(|r| EpisodeRow::from_record(&r)) {
            Ok(row) => rows.push(row),
            Err(_) if rdr.at_end() => torn = true,
            Err(e) => anyhow::bail!("{}: malformed row: {e}", path.display()),
        }
    }
    if torn || (!text.is_empty() && !text.ends_with('\n')) {
        let mut s = EpisodeRow::header().to_string();
        for r in &rows {
            s.push_str(&r.to_line());
        }
        trinav_core::io::write_atomic(path, s.as_bytes())?;
    }
    Ok(rows)
}

/// Minimal CSV support for our own numeric rows (no quoting needed: no field holds a comma).
mod csv_lite {
    pub struct Reader<'a> {
        lines: std::iter::Peekable<std::str::Lines<'a>>,
        header_skipped: bool,
    }
    impl<'a> Reader<'a> {
        pub fn new(text: &'a str) -> Self {
            Self { lines: text.lines().peekable(), header_skipped: false }
        }
        pub fn next_record(&mut self) -> Option<anyhow::Result<Vec<String>>> {
            if !self.header_skipped {
                self.header_skipped = true;
                self.lines.next()?;
            }
            let line = self.lines.next()?;
            Some(Ok(line.split(',').map(|s| s.to_string()).collect()))
        }
        pub fn at_end(&mut self) -> bool {
            self.lines.peek().is_none()
        }
    }
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x}")).unwrap_or_default()
}

impl EpisodeRow {
    /// The CSV header line.
    pub fn header() -> &'static str {
        "method,suite,size,level,layout_seed,target,outcome,steps,path_length,clearance,clearance_surface,smoothness,plan_time_ms,energy_j,collider,collider_kind,collider_bearing_rad,collider_warning_steps,scenario,repeat\n"
    }

    /// One CSV line (with the trailing newline).
    pub fn to_line(&self) -> String {
        // Collider columns: index, kind, bearing (rad, body frame), steps between a beam's
        // first return from it and the contact (`never` if none did); all empty without a
        // collision.
        let contact = match &self.contact {
            None => ",,,".to_string(),
            Some(c) => format!(
                "{},{},{},{}",
                c.obstacle,
                c.kind.as_str(),
                c.bearing,
                c.warning_steps.map_or("never".to_string(), |s| s.to_string())
            ),
        };
        // World columns: suite, size, level, layout seed for a suite instance; scenario
        // file and repeat for a file instance; the others are empty.
        let (suite, size, level, layout, file, repeat) = match &self.instance.world {
            World::Suite { suite, size, level, layout_seed } => (
                suite.to_string(),
                size.to_string(),
                level.to_string(),
                layout_seed.to_string(),
                String::new(),
                String::new(),
            ),
            World::File { scenario, repeat } => (
                String::new(),
                String::new(),
                String::new(),
                String::new(),
                scenario.clone(),
                repeat.to_string(),
            ),
        };
        format!(
            "{},{suite},{size},{level},{layout},{},{},{},{},{},{},{},{},{},{contact},{file},{repeat}\n",
            self.method,
            self.instance.target,
            self.outcome,
            self.steps,
            self.path_length,
            opt(self.clearance),
            opt(self.clearance_surface),
            self.smoothness,
            self.plan_time_ms,
            self.energy_j
        )
    }

    fn from_record(f: &[String]) -> Result<Self> {
        anyhow::ensure!(f.len() == 20, "expected 20 fields, found {}", f.len());
        let num = |i: usize| -> Result<f64> {
            f[i].parse::<f64>().with_context(|| format!("field {i}: `{}`", f[i]))
        };
        let optn = |i: usize| -> Result<Option<f64>> {
            if f[i].is_empty() {
                Ok(None)
            } else {
                num(i).map(Some)
            }
        };
        Ok(EpisodeRow {
            method: f[0].clone(),
            instance: Instance {
                world: if f[18].is_empty() {
                    World::Suite {
                        suite: f[1].parse::<Suite>().map_err(|e| anyhow::anyhow!("suite: {e}"))?,
                        size: f[2].parse::<SuiteSize>().map_err(|e| anyhow::anyhow!("size: {e}"))?,
                        level: f[3].parse::<Level>().map_err(|e| anyhow::anyhow!("level: {e}"))?,
                        layout_seed: f[4].parse().with_context(|| format!("layout_seed: `{}`", f[4]))?,
                    }
                } else {
                    World::File {
                        scenario: f[18].clone(),
                        repeat: f[19].parse().with_context(|| format!("repeat: `{}`", f[19]))?,
                    }
                },
                target: f[5].parse().with_context(|| format!("target: `{}`", f[5]))?,
            },
            outcome: f[6].parse::<Termination>().map_err(|e| anyhow::anyhow!("outcome: {e}"))?,
            steps: f[7].parse()?,
            path_length: num(8)?,
            clearance: optn(9)?,
            clearance_surface: optn(10)?,
            smoothness: num(11)?,
            plan_time_ms: num(12)?,
            energy_j: num(13)?,
            contact: if f[14].is_empty() {
                None
            } else {
                Some(Contact {
                    obstacle: f[14].parse().with_context(|| format!("field 14: `{}`", f[14]))?,
                    kind: f[15].parse::<ObstacleKind>().map_err(|e| anyhow::anyhow!("field 15: {e}"))?,
                    bearing: num(16)?,
                    warning_steps: match f[17].as_str() {
                        "never" => None,
                        v => Some(v.parse().with_context(|| format!("field 17: `{v}`"))?),
                    },
                })
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(contact: Option<Contact>) -> EpisodeRow {
        EpisodeRow {
            method: "mpc".into(),
            instance: Instance::suite(Suite::Paper, SuiteSize::S5, Level::High, 3, 1),
            outcome: if contact.is_some() { Termination::Collision } else { Termination::Success },
            steps: 41,
            path_length: 2.0500000000000003,
            clearance: Some(0.1 + 0.2),
            clearance_surface: None,
            smoothness: 1.0 / 3.0,
            plan_time_ms: 0.204,
            energy_j: 33.25,
            contact,
        }
    }

    fn tmp(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("trinav-runner-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d.join("episodes.csv")
    }

    #[test]
    fn rows_round_trip_exactly_with_and_without_a_contact() {
        let rows = vec![
            row(None),
            row(Some(Contact {
                obstacle: 7,
                kind: ObstacleKind::Moving,
                bearing: -1.2345678901234567,
                warning_steps: None,
            })),
            row(Some(Contact {
                obstacle: 0,
                kind: ObstacleKind::Wall,
                bearing: 0.5,
                warning_steps: Some(12),
            })),
        ];
        let path = tmp("roundtrip");
        let mut text = EpisodeRow::header().to_string();
        for r in &rows {
            text.push_str(&r.to_line());
        }
        std::fs::write(&path, &text).unwrap();
        let back = read_rows(&path).unwrap();
        assert_eq!(back.len(), 3);
        for (a, b) in rows.iter().zip(&back) {
            assert_eq!(a.to_line(), b.to_line());
            assert_eq!(a.contact, b.contact);
            assert_eq!(a.clearance, b.clearance);
        }
        assert!(text.contains(",7,moving,-1.2345678901234567,never,,\n"), "{text}");
        assert!(text.contains("mpc,paper,5,high,3,1,"), "{text}");
    }

    #[test]
    fn a_torn_last_line_is_dropped_and_the_file_repaired() {
        let path = tmp("torn");
        let full = row(None).to_line();
        std::fs::write(&path, format!("{}{full}{}", EpisodeRow::header(), &full[..20])).unwrap();
        assert_eq!(read_rows(&path).unwrap().len(), 1);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), format!("{}{full}", EpisodeRow::header()));
    }

    #[test]
    fn a_file_from_another_version_is_refused_clearly() {
        let path = tmp("old");
        std::fs::write(&path, "method,size,level,layout_seed,target,outcome\nmpc,5,high,0,0,success\n")
            .unwrap();
        let e = read_rows(&path).unwrap_err().to_string();
        assert!(e.contains("header") && e.contains("another --out"), "{e}");
        let path = tmp("badkind");
        let line =
            row(None).to_line().replace(",,,,,,\n", ",3,rock,0.1,never,,\n").replace("success", "collision");
        std::fs::write(&path, format!("{}{line}{line}", EpisodeRow::header())).unwrap();
        let e = read_rows(&path).unwrap_err().to_string();
        assert!(e.contains("rock"), "{e}");
    }

    #[test]
    fn an_unknown_outcome_is_refused_naming_the_column_and_the_outcomes() {
        let path = tmp("badoutcome");
        let line = row(None).to_line().replace("success", "crashed");
        std::fs::write(&path, format!("{}{line}{line}", EpisodeRow::header())).unwrap();
        let e = read_rows(&path).unwrap_err().to_string();
        let want = "outcome: unknown termination `crashed` (allowed: success, collision, exit, timeout)";
        assert!(e.contains(want), "{e}");
    }
}
