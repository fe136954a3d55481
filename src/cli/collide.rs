//! The cell in `check`: the scene a program names (`SCENE`, or `--scene`), read and parsed, and
//! the plan swept through it (`armc_cell::sweep`) as E305 diagnostics.

use super::args::ProgramOpts;
use armc::files;
use armc_cell::arm::ArmShapes;
use armc_cell::scene::Scene;
use armc_cell::sweep::{self, Step, Timeline};
use armc_lang::motion::MotionProgram;
use armc_lang::{ast, Code, Diagnostic};
use armc_planner::plan::Plan;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The scene file a program runs in: `--scene`, else its `SCENE` (relative to the program),
/// with the statement's span when it came from there.
pub fn scene_path(
    program: &ast::Program,
    path: &Path,
    opts: &ProgramOpts,
) -> Option<(PathBuf, Option<armc_lang::Span>)> {
    if let Some(p) = &opts.scene {
        return Some((p.clone(), None));
    }
    let (name, span) = program.scene.as_ref()?;
    let dir = path.parent().unwrap_or(Path::new(""));
    Some((dir.join(name), Some(*span)))
}

/// Reads and parses a scene: E001 when it cannot be read, E500 when invalid, E501 when its parts
/// overlap — each a bad input, exit status 2, as `run --scene` has always said (the bool).
pub fn load(path: &Path, span: Option<armc_lang::Span>) -> Result<Scene, Box<(Diagnostic, bool)>> {
    let diag = |code, message: String| match span {
        Some(s) => Diagnostic::new(code, s, message),
        None => Diagnostic::whole_file(code, message),
    };
    let text = files::read_text(path, "scene", files::MAX_BYTES)
        .map_err(|e| Box::new((diag(Code::E001, e.to_string()), true)))?;
    let scene =
        Scene::from_toml(&text, &path.display().to_string()).map_err(|e| Box::new((diag(Code::E500, e), true)))?;
    match scene.overlap() {
        Some(why) => Err(Box::new((diag(Code::E501, format!("scene {}: {why}", path.display())), true))),
        None => Ok(scene),
    }
}

/// The plan swept through the scene: one E305 per contact, at the statement that began it.
pub fn collisions(plan: &Plan, motions: &MotionProgram, scene: &Scene) -> Vec<Diagnostic> {
    let arm = match ArmShapes::from_robot(&plan.robot) {
        Ok(a) => a,
        Err(e) => return vec![Diagnostic::whole_file(Code::E500, format!("the arm's shapes: {e}"))],
    };
    let steps: Vec<Step> = plan
        .segments
        .iter()
        .map(|s| Step { t_start: s.t_start, moves: s.is_move(), magnet: s.kind.switches_magnet().then_some(s.magnet) })
        .collect();
    let joints_at = |t: f64| plan.sample(t).joints;
    let timeline = Timeline { steps: &steps, duration: plan.duration, joints_at: &joints_at };
    let hits = sweep::sweep(&arm, scene, plan.robot.magnet.touch_mm, &timeline);
    let findings = armc_cell::magnet::check(&arm, scene, &plan.robot.magnet, &timeline);
    // One diagnostic per statement, counting its other evaluations that collided too.
    let mut by_span: HashMap<(usize, usize), usize> = HashMap::new();
    let mut out: Vec<(Diagnostic, u64)> = Vec::new();
    for h in hits {
        let seg = &plan.segments[h.step];
        let key = (seg.span.start, seg.span.end);
        if let Some(&i) = by_span.get(&key) {
            out[i].1 += 1;
            continue;
        }
        let context = match motions.motions.get(h.step) {
            Some(m) if motions.motions.len() == plan.segments.len() => motions.context_text(m.context),
            _ => String::new(),
        };
        let context = if context.is_empty() { String::new() } else { format!(" ({context})") };
        // A contact that lasts beyond its statement (into a WAIT, a lift) is still this one.
        let later = plan.segments.get(h.step + 1).is_some_and(|s| h.to_s > s.t_start);
        let mut span =
            if later { format!(", in contact from t = {:.2} s to {:.2} s", h.from_s, h.to_s) } else { String::new() };
        if h.touched.len() > 1 {
            span.push_str(&format!(" (touching {})", h.touched.join(", ")));
        }
        let d = Diagnostic::new(Code::E305, seg.span, format!("at t = {:.2} s {}{span}{context}", h.t, h.describe()))
            .with_help("move the path clear of it: approach from above, or add a point between");
        by_span.insert(key, out.len());
        out.push((d, 0));
    }
    let magnet = findings.into_iter().filter_map(|f| {
        let seg = plan.segments.get(f.step())?;
        let (code, help) = match &f {
            armc_cell::magnet::Finding::NothingToLift { .. } => {
                (Code::W306, "switch the magnet on with its face on the part's top (or within the gap it lifts from)")
            }
            armc_cell::magnet::Finding::Dropped { .. } => {
                (Code::W307, "lower the part onto its place before MAGNET OFF")
            }
        };
        Some(Diagnostic::new(code, seg.span, f.message()).with_help(help))
    });
    let mut magnet: Vec<Diagnostic> = magnet.collect();
    // One warning per statement (a MAGNET in a loop is judged at every pass; the first tells it).
    let mut told = std::collections::HashSet::new();
    magnet.retain(|d| told.insert((d.code.as_str(), d.span.map(|s| (s.start, s.end)))));
    out.into_iter()
        .map(|(mut d, others)| {
            if others > 0 {
                let s = if others == 1 { "" } else { "s" };
                d.help = d.help.map(|h| format!("{h}; {others} other evaluation{s} of this statement also collided"));
            }
            d
        })
        .chain(magnet)
        .collect()
}
