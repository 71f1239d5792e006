//! The report: one Markdown file rendered from the stage reports, section by section.

use super::ablation::{self, AblationId};
use super::ablation_stage::AblationReport;
use super::env::EnvReport;
use super::figure_stage::{FiguresReport, PathSteps};
use super::figures::Figure;
use super::sshape::{self, SShapeReport, SShapeSetting};
use super::stage::{Shipped, StageTime};
use super::{efficiency, tables, Options, Plan};
use crate::method::MethodId;
use crate::paper::{self, LabelledTable};
use std::fmt::Write;
use std::path::Path;
use trinav_nav::presets::PAPER_STEPS;
use trinav_planners::SShapeConfig;

/// Everything the stages produced; `None` for a stage the plan disabled.
pub struct Reports {
    /// Stage 1.
    pub env: EnvReport,
    /// Stage 2.
    pub ablations: Option<AblationReport>,
    /// Stage 3.
    pub sshape: Option<SShapeReport>,
    /// Stage 4.
    pub efficiency: Option<Vec<efficiency::Efficiency>>,
    /// Stage 5.
    pub figures: Option<FiguresReport>,
}

/// How the run went: for the header and the last section.
pub struct RunFacts<'a> {
    /// Stage times, in the order the stages ran.
    pub times: &'a [StageTime],
    /// Wall time of the whole invocation (s).
    pub seconds: f64,
    /// The shipped learned policies found.
    pub shipped: &'a [Shipped],
    /// Notes from the stages.
    pub notes: &'a [String],
}

/// The whole report.
pub fn render(opts: &Options, reports: &Reports, facts: &RunFacts<'_>) -> String {
    let out = &opts.out;
    let mut s = header(opts, facts);
    env_section(&mut s, out, &opts.plan, &reports.env);
    match &reports.ablations {
        Some(a) => ablation_section(&mut s, &opts.plan, a),
        None => section_off(&mut s, "## 2. Grid-map and reward ablations\n", "Not run"),
    }
    match &reports.sshape {
        Some(r) => sshape_section(&mut s, r),
        None => section_off(&mut s, "## 3. S-shape amplitude and frequency, with energy\n", "Not run"),
    }
    match &reports.efficiency {
        Some(e) => efficiency_section(&mut s, &opts.plan, e),
        None => section_off(&mut s, "## 4. Model efficiency (`tab:model_efficiency`)\n", "Not run"),
    }
    match &reports.figures {
        Some(f) => figures_section(&mut s, out, f),
        None => section_off(&mut s, "## 5. Figures\n", "Not drawn"),
    }
    let _ = writeln!(
        s,
        "## Not reproduced\n\nThe real-flight tables (`tab:real_test_info_*`) need the Crazyflie; \
         `trinav` has no recorded flights in this report.\n"
    );
    if !facts.notes.is_empty() {
        let _ = writeln!(s, "## Notes from this run\n");
        for n in facts.notes {
            let _ = writeln!(s, "- {n}");
        }
        let _ = writeln!(s);
    }
    s
}

fn section_off(s: &mut String, title: &str, what: &str) {
    let _ = writeln!(s, "{title}");
    let _ = writeln!(s, "{what} (disabled in this plan).\n");
}

fn rel(out: &Path, p: &Path) -> String {
    p.strip_prefix(out).unwrap_or(p).to_string_lossy().replace('\\', "/")
}

fn embed(s: &mut String, out: &Path, f: &Figure) {
    let _ = write!(s, "![{}]({})", f.caption, rel(out, &f.png));
    if let Some(svg) = &f.svg {
        let _ = write!(s, " ([SVG]({}))", rel(out, svg));
    }
    let _ = writeln!(s, "\n");
}

fn bullets(s: &mut String, intro: &str, items: &[String]) {
    let _ = writeln!(s, "{intro}\n");
    for d in items {
        let _ = writeln!(s, "- {d}");
    }
    let _ = writeln!(s);
}

/// `17,283`.
fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

fn env_section(s: &mut String, out: &Path, plan: &Plan, env: &EnvReport) {
    let _ = writeln!(s, "## 1. Environment comparison\n");
    let _ = writeln!(
        s,
        "Paper tables `tab:env_comparison_5` and `tab:env_comparison_20`: the paper's five methods \
         plus DWA, APF and an oracle that sees every obstacle (not in the paper). `Paper %` is the \
         paper's success rate; `Verdict` says whether it lies inside our 95 % Wilson interval. \
         Two-value cells are `ours / paper`. Plan time is the wall time of one planner call on this \
         machine (the paper's Webots/Python times are not comparable in absolute terms).\n"
    );
    for &size in &plan.env_sizes {
        let _ = writeln!(s, "### {size} x {size} m\n");
        let _ = writeln!(s, "{}", tables::env_table(size, &env.cells, &env.methods));
        let diffs = tables::env_differences(size, &env.cells);
        if diffs.is_empty() && !env.cells.is_empty() {
            let _ = writeln!(s, "Every paper success rate of this size lies inside our 95 % interval.\n");
        } else if !diffs.is_empty() {
            bullets(
                s,
                "**Where we differ from the paper** (paper's rate outside our 95 % interval):",
                &diffs,
            );
        }
        let claims = tables::ranking_claims(size, &env.cells);
        if !claims.is_empty() {
            bullets(s, "Headline orderings at the high level:", &claims);
        }
        for (_, figs) in env.figures.iter().filter(|(z, _)| *z == size) {
            for f in figs {
                embed(s, out, f);
            }
        }
    }
    if !env.cells.is_empty() {
        s.push_str(&crate::summary::layouts_markdown(&env.cells, Some(&crate::summary::paper_success)));
        s.push('\n');
    }
    if let Some(cells) = &env.dense {
        let _ = writeln!(s, "### The dense suite\n");
        let _ = writeln!(
            s,
            "The same methods and instances on the `dense` suite (obstacles over the whole target ring, \
             targets all around it: the rules before the calibration; docs/evaluation.md), whose worlds \
             differ from the paper's, so its `Paper %` column is for orientation only.\n"
        );
        for &size in &plan.env_sizes {
            let _ = writeln!(s, "#### {size} x {size} m, dense\n");
            let _ = writeln!(s, "{}", tables::env_table(size, cells, &env.methods));
        }
    }
}

fn ablation_section(s: &mut String, plan: &Plan, a: &AblationReport) {
    let _ = writeln!(s, "## 2. Grid-map and reward ablations\n");
    let missing = a.missing();
    let _ = writeln!(
        s,
        "Setting: 20 x 20 m, moderate (the paper's `ABLATION_SETTING`), standard method \
         (`paper-standard` preset, no S-shape), {} instances per row. Each variant changes one \
         field of the preset's `NavEnvConfig` and is trained with seed {} for {} environment \
         steps ({}); the row whose configuration is the preset's uses the shipped `paper-standard` \
         policy, which is the paper's default row in every table (the preset uses the paper's \
         2 x 2 m grid). {} of {} checkpoints \
         ({} variants, the default, and the retrained default when budgets differ) are \
         available in this run.\n",
        a.instances,
        plan.train.seed,
        plan.train.steps,
        if plan.train.steps == PAPER_STEPS { "the paper's budget" } else { "the preset's long budget" },
        a.sources.len() - missing,
        a.sources.len(),
        ablation::trainable_variants().len(),
    );
    let retrained = a.cell(&AblationId::Retrained);
    if retrained.is_some() {
        let _ = writeln!(
            s,
            "**Budgets differ:** the variants were trained for fewer steps than the shipped \
             `paper-standard` policy ({} steps) that the **default** rows use, so each table \
             also has a row *default, retrained like the variants* (the default configuration \
             trained with the variants' seed and budget): compare the variants with that row, \
             not with the shipped default. Its paper columns repeat the paper's default row.\n",
            ablation::base_preset().long_steps
        );
    }
    if missing > 0 {
        let _ = writeln!(
            s,
            "**Not all variants evaluated:** {missing} variant(s) have neither a shipped checkpoint \
             (`<policies>/ablations/<id>/`) nor a cached one, and this run {}. Their rows show the \
             paper's numbers only. Run `trinav reproduce` or `trinav reproduce --quick` without \
             `--no-train` to train them (cached afterwards).\n",
            if plan.train.train_missing { "failed to train them" } else { "does not train (--no-train)" }
        );
    }
    for t in &ablation::tables() {
        ablation_table(s, a, t);
    }
}

fn source_of(a: &AblationReport, id: &AblationId) -> String {
    a.sources.get(id).map(|s| format!("`{id}`: {}", s.describe())).unwrap_or_default()
}

fn ablation_table(s: &mut String, a: &AblationReport, t: &LabelledTable) {
    let _ = writeln!(s, "### {} (`{}`)\n", t.info.caption, t.info.label);
    let mut lines: Vec<tables::AblationLine<'_>> = a
        .variants
        .iter()
        .filter(|v| v.table == t.info.label)
        .zip(t.rows.iter())
        .map(|(v, r)| tables::AblationLine {
            param_label: r.param_label,
            is_default: r.is_default,
            paper: r.metrics,
            ours: a.cell(&v.id),
            source: source_of(a, &v.id),
        })
        .collect();
    let best = tables::best_row_sentence(&lines);
    if let (Some(c), Some(d)) = (a.cell(&AblationId::Retrained), t.rows.iter().find(|r| r.is_default)) {
        lines.push(tables::AblationLine {
            param_label: "default, retrained like the variants",
            is_default: false,
            paper: d.metrics,
            ours: Some(c),
            source: source_of(a, &AblationId::Retrained),
        });
    }
    let _ = writeln!(s, "{}", tables::ablation_table(t, &lines, false));
    let _ = writeln!(s, "{best}\n");
    let _ = writeln!(s, "Paper's note: {}\n", t.info.note);
}

fn sshape_section(s: &mut String, r: &SShapeReport) {
    let _ = writeln!(s, "## 3. S-shape amplitude and frequency, with energy\n");
    if !r.policy_found {
        let _ = writeln!(s, "**Not run:** no shipped `paper-enhanced` policy.\n");
    }
    let (size, level) = sshape::cell();
    let _ = writeln!(
        s,
        "Setting: {size} x {size} m, {level}, the shipped enhanced policy (`paper-enhanced`, trained without \
         S-shape, which it gets only in flight: docs/training.md) wrapped at execution in `SShape` \
         with each (A, w); epsilon = {} rad/s; \
         commands clipped to the yaw-rate bounds (A w exceeds r_max for every row but A = 0). \
         A = 0 is the same policy with no S-shape wrapper (\"without S-shape movement\"). {} \
         instances per row. Energy is our kinematic-model surrogate over successful episodes (the \
         paper's is Webots battery consumption), so compare energies between rows, not with the \
         paper in absolute terms.\n",
        SShapeConfig::default().epsilon,
        r.instances
    );
    for (t, settings) in [
        (&paper::SSHAPE_AMPLITUDE, SShapeSetting::AMPLITUDE),
        (&paper::SSHAPE_FREQUENCY, SShapeSetting::FREQUENCY),
    ] {
        let lt = paper::ablation_table(&t.info.label).expect("a table of the paper");
        let _ = writeln!(s, "### {} (`{}`)\n", lt.info.caption, lt.info.label);
        let lines: Vec<tables::AblationLine<'_>> = lt
            .rows
            .iter()
            .zip(settings)
            .map(|(row, setting)| tables::AblationLine {
                param_label: row.param_label,
                is_default: row.is_default,
                paper: row.metrics,
                ours: r.cell(setting),
                source: format!("`{}`", setting.method()),
            })
            .collect();
        let _ = writeln!(s, "{}", tables::ablation_table(&lt, &lines, true));
        let _ = writeln!(s, "{}\n", tables::best_row_sentence(&lines));
        let _ = writeln!(s, "Paper's note: {}\n", lt.info.note);
    }
}

fn efficiency_section(s: &mut String, plan: &Plan, eff: &[efficiency::Efficiency]) {
    let _ = writeln!(s, "## 4. Model efficiency (`tab:model_efficiency`)\n");
    if eff.is_empty() {
        let _ = writeln!(s, "**Not run:** no shipped `paper-standard` or `paper-nomap` policy.\n");
        return;
    }
    let _ = writeln!(
        s,
        "Measured on this machine, single-threaded, {} timed calls after a warm-up; the full \
         planner step is the median of one 20 x 20 high episode's planner calls (layout 0, \
         target 0). The paper's latency hardware is not stated.\n",
        plan.latency_calls
    );
    let _ = writeln!(s, "{}", efficiency::table(eff));
    let paper = &paper::MODEL_EFFICIENCY;
    let Some(e) = eff.iter().find(|e| e.method == MethodId::PpoStandard.name()) else { return };
    if e.params as u64 != paper.total_parameters {
        let _ = writeln!(
            s,
            "**Differs:** our standard policy has {} parameters, the paper's {}.\n",
            e.params,
            thousands(paper.total_parameters)
        );
    } else {
        let _ = writeln!(s, "Parameter count and size match the paper exactly.\n");
    }
    let n = MethodId::PpoStandard.preset().map_or(0, |p| p.env.grid.n);
    let _ = writeln!(
        s,
        "Our inference is {:.0}x faster than the paper's {:.2} ms (Rust, no framework \
         overhead); the full step including the {n} x {n} grid map is {:.3} ms.\n",
        paper.inference_latency_ms / e.act_median_ms,
        paper.inference_latency_ms,
        e.step_median_ms
    );
}

fn figures_section(s: &mut String, out: &Path, f: &FiguresReport) {
    let _ = writeln!(s, "## 5. Figures\n");
    let _ = writeln!(s, "### Test environments (layout seed {})\n", f.layout_seed);
    if let Some(figs) = &f.layouts {
        let levels: Vec<String> = trinav_sim::Level::ALL.iter().map(|l| l.to_string()).collect();
        let _ = writeln!(s, "| | {} |\n|{}", levels.join(" | "), "---|".repeat(levels.len() + 1));
        for size in trinav_sim::SuiteSize::ALL {
            let _ = write!(s, "| {size} x {size} m |");
            for fig in figs.iter().filter(|fig| fig.caption.starts_with(&format!("{size} x"))) {
                let _ = write!(s, " ![{}]({}) |", fig.caption, rel(out, &fig.png));
            }
            let _ = writeln!(s);
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "### Trajectories of every method on one instance\n");
    if let Some((fig, outcomes)) = &f.trajectories {
        embed(s, out, fig);
        let outcomes: Vec<String> =
            outcomes.iter().map(|(m, o)| format!("{} {o}", MethodId::table_name_of(m))).collect();
        let _ = writeln!(
            s,
            "Outcomes: {}. Heading arrows coloured by yaw (-pi purple, pi yellow).\n",
            outcomes.join(", ")
        );
    }
    let _ = writeln!(s, "### Path steps: environment | G | g\n");
    match &f.path_steps {
        PathSteps::Drawn(m, figs) => {
            let _ = writeln!(
                s,
                "{} on the same instance; G is the planner's own grid map (robot-centred, \
                 heading up), g its 8 x 8 block mean fed to the policy.\n",
                m.table_name()
            );
            for fig in figs {
                embed(s, out, fig);
            }
        }
        PathSteps::Failed => {}
        PathSteps::NoPolicy => {
            let _ = writeln!(s, "Not drawn: no shipped policy with a grid map.\n");
        }
    }
    let _ = writeln!(s, "### Training curves of the shipped policies\n");
    for fig in &f.curves {
        embed(s, out, fig);
    }
    if f.curves.is_empty() {
        let _ = writeln!(s, "No `progress.csv` next to any shipped policy.\n");
    }
}

fn header(opts: &Options, facts: &RunFacts<'_>) -> String {
    let plan = &opts.plan;
    let per_cell = plan.layouts as usize * plan.targets;
    let mut s = String::new();
    let _ = writeln!(s, "# trinav: reproduction of the paper's tables\n");
    let _ = writeln!(
        s,
        "Mode: **{}**. Command: `{}`. Wall time of this invocation: {:.0} s ({} worker threads).\n",
        if plan.quick { "quick" } else { "full" },
        opts.command,
        facts.seconds,
        rayon::current_num_threads()
    );
    let policies = if facts.shipped.is_empty() {
        "none found".to_string()
    } else {
        facts.shipped.iter().map(|p| format!("`{}`", p.method)).collect::<Vec<_>>().join(", ")
    };
    let _ = writeln!(
        s,
        "Instances: layout seeds {}..{} x {} target(s) = {per_cell} episodes per (method, cell); every \
         instance (layout, target, simulator seed) is identical for every method. Kinematic vehicle \
         model, sensor noise on. Policies from `{}`: {policies}.\n",
        plan.first_layout,
        plan.first_layout + plan.layouts,
        plan.targets,
        opts.policies.display(),
    );
    if plan.quick {
        let full = Plan::full();
        let _ = writeln!(
            s,
            "Quick mode: with {per_cell} episodes per cell the 95 % intervals are wide (about ±20 points at \
             50 %); a paper number inside our interval is weak evidence. The full run (`trinav \
             reproduce`) uses {} layouts x {} targets = {} per cell (±5 points).\n",
            full.layouts,
            full.targets,
            full.layouts as usize * full.targets
        );
    }
    s.push_str(CONVENTIONS);
    let _ = writeln!(
        s,
        "### Stage times\n\n| stage | wall time (s) | episodes (run now / total) |\n|---|---|---|"
    );
    for t in facts.times {
        let _ = writeln!(s, "| {} | {:.1} | {} / {} |", t.name, t.seconds, t.episodes_run, t.episodes_total);
    }
    let _ = writeln!(
        s,
        "\nPer-episode CSVs: `env/episodes.csv`, `ablations/episodes.csv`, `sshape/episodes.csv` \
         (a rerun resumes and only runs missing episodes). Figures: `figures/` (PNG; SVG beside the \
         charts, trajectories, suite layouts and path-step panels).\n"
    );
    s
}

/// How the report's columns are defined.
const CONVENTIONS: &str = "### Conventions\n\n\
- Success: target reached (capture radius 0.1 m) without collision or exit within 512 \
  steps; rate with its 95 % Wilson interval over all episodes.\n\
- Plan time: mean wall time of the planner call per step (map update + features + \
  inference, or the solver), averaged over all episodes, on this machine.\n\
- Path length, smoothness and energy: over **successful** episodes only (a collision after \
  a few steps would otherwise read as a short, smooth, cheap path).\n\
- Clearance: mean over steps of the distance to the nearest obstacle **centre** (the \
  paper's formula), over all episodes; N/A without obstacles. The surface convention is in \
  the per-stage `summary.csv`.\n\
- Smoothness: sum of absolute turning angles between consecutive motion vectors (rad).\n\
- Energy: the simulator's electrical-energy surrogate for the kinematic model (J); the \
  paper's is Webots battery consumption.\n\n";

#[cfg(test)]
mod tests {
    use super::thousands;

    #[test]
    fn thousands_groups_digits_like_the_paper() {
        assert_eq!(thousands(17_283), "17,283");
        assert_eq!(thousands(283), "283");
        assert_eq!(thousands(1_000_000), "1,000,000");
    }
}
