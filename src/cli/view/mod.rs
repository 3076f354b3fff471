//! `pardyn view`: the robot in 3D in one self-contained HTML file (three.js inlined, the scene as
//! JSON), at a pose, along a simulation (time slider, play/pause, speed, the actuators' q and τ
//! at the current time) or over a workspace map (a point cloud coloured by a value or a label).
//! The page works offline from a `file://` address; see `assets/three/README.md` for the
//! vendored three.js.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use nalgebra::Vector6;

use pardyn::Model;
use pardyn::scene::{Scene, WorkspaceMap};

use super::OutputArg;
use super::table::{Layout, POSE, numbered, read_table};

/// The page, with `{{TITLE}}`, `{{SCENE}}`, `{{THREE}}` and `{{ORBIT}}` to fill.
const PAGE: &str = include_str!("page.html");
/// three.js r170, `build/three.module.min.js` (MIT).
const THREE: &str = include_str!("../../../assets/three/three.module.min.js");
/// three.js r170, `examples/jsm/controls/OrbitControls.js` (MIT).
const ORBIT: &str = include_str!("../../../assets/three/OrbitControls.js");

/// The most frames a page carries (a longer simulation is evenly thinned, its last frame kept):
/// a few megabytes of page at most.
pub const MAX_FRAMES: usize = 2000;

/// Arguments of `pardyn view`.
#[derive(Debug, Args)]
pub struct ViewArgs {
    #[command(flatten)]
    io: OutputArg,
    /// The pose to show, `x,y,z,psi,theta,phi` (m, rad) [default: home].
    #[arg(long, value_name = "X,Y,Z,PSI,THETA,PHI", allow_hyphen_values = true)]
    pose: Option<String>,
    /// A simulation to play: a CSV with `t,x..phi` and optionally `tau1..tau6` (the
    /// `simulation.csv` of `pardyn simulate` and the demo).
    #[arg(long, value_name = "FILE.csv", conflicts_with = "pose")]
    simulation: Option<PathBuf>,
    /// A workspace map: a CSV with `x,y,z` (positions of P, m) and columns to colour by.
    #[arg(long, value_name = "FILE.csv")]
    workspace: Option<PathBuf>,
    /// Colour the workspace map by this numeric column (a capability measure).
    #[arg(long, value_name = "COLUMN", requires = "workspace")]
    color_by: Option<String>,
    /// Colour the workspace map by this text column [default: `limit`, when the map has it].
    #[arg(long, value_name = "COLUMN", requires = "workspace", conflicts_with = "color_by")]
    label_by: Option<String>,
}

/// The page of `scene`, titled `title`: pure, every byte inlined.
pub fn page(scene: &Scene, title: &str) -> Result<String> {
    // `<` escaped so that no text of the scene can end its script element.
    let json = serde_json::to_string(scene)?.replace('<', "\\u003c");
    let title: String = title
        .chars()
        .map(|c| match c {
            '<' => "&lt;".to_string(),
            '>' => "&gt;".to_string(),
            '&' => "&amp;".to_string(),
            c => c.to_string(),
        })
        .collect();
    Ok(PAGE
        .replacen("{{SCENE}}", &json, 1)
        .replacen("{{THREE}}", THREE, 1)
        .replacen("{{ORBIT}}", ORBIT, 1)
        .replace("{{TITLE}}", &title))
}

/// One simulated instant: t (s), the pose, the actuator forces if known.
pub type Instant = (f64, Vector6<f64>, Option<Vector6<f64>>);

/// A simulation's frames from its records CSV: `t`, the pose, and `tau1..tau6` if present,
/// evenly thinned to [`MAX_FRAMES`].
pub fn simulation_frames(path: &Path) -> Result<Vec<Instant>> {
    let file = std::fs::File::open(path)
        .with_context(|| format!("cannot open the simulation {}", path.display()))?;
    let tau = numbered("tau");
    let layout = Layout {
        required: std::iter::once("t").chain(POSE).collect(),
        optional: vec![tau.iter().map(String::as_str).collect()],
        outputs: vec![],
        ..Default::default()
    };
    let mut frames = Vec::new();
    read_table(file, &layout, None, |_, row, _| {
        let v = row.values();
        frames.push((
            v[0],
            Vector6::from_column_slice(&v[1..7]),
            row.group(0).map(Vector6::from_column_slice),
        ));
        Ok(())
    })
    .with_context(|| format!("simulation file {}", path.display()))?;
    if frames.is_empty() {
        bail!("the simulation file {} has no rows", path.display());
    }
    Ok(thin(frames, MAX_FRAMES))
}

/// Every k-th item so that at most about `max` remain, the last always kept.
pub fn thin<T>(items: Vec<T>, max: usize) -> Vec<T> {
    let n = items.len();
    let stride = n.div_ceil(max.max(1)).max(1);
    items.into_iter().enumerate().filter(|(k, _)| k % stride == 0 || *k == n - 1).map(|(_, t)| t).collect()
}

/// A workspace map from a CSV of `x,y,z` and the column to colour by. Rows whose colour value is
/// empty (such as the cells outside a workspace, which have no conditioning) are left out.
fn workspace_map(path: &Path, color_by: Option<&str>, label_by: Option<&str>) -> Result<WorkspaceMap> {
    let read = |label: Option<&str>| -> Result<WorkspaceMap> {
        let file = std::fs::File::open(path)
            .with_context(|| format!("cannot open the workspace {}", path.display()))?;
        let layout =
            Layout { required: vec!["x", "y", "z"], optional: vec![], outputs: vec![], ..Default::default() };
        let mut map = WorkspaceMap {
            points: vec![],
            value_name: color_by.map(String::from),
            values: color_by.map(|_| vec![]),
            labels: label.map(|_| vec![]),
        };
        read_table(file, &layout, color_by.or(label), |line, row, text| {
            let v = row.values();
            match (&mut map.values, text) {
                (Some(values), Some(t)) => {
                    if t.is_empty() {
                        return Ok(());
                    }
                    let value = t.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                        anyhow::anyhow!(
                            "line {line}, column `{}`: `{t}` is not a finite number",
                            color_by.unwrap_or("")
                        )
                    })?;
                    values.push(value);
                }
                _ => {
                    if let (Some(labels), Some(t)) = (&mut map.labels, text) {
                        labels.push(t.to_string());
                    }
                }
            }
            map.points.push([v[0], v[1], v[2]]);
            Ok(())
        })
        .with_context(|| format!("workspace file {}", path.display()))?;
        Ok(map)
    };
    match (color_by, label_by) {
        (None, None) => {
            // The limiting constraint, when the map names it; else one colour.
            read(Some("limit")).or_else(|_| read(None))
        }
        _ => read(label_by),
    }
}

/// `x,y,z,psi,theta,phi` as a pose; errors name the value.
fn parse_pose(text: &str) -> Result<Vector6<f64>> {
    Ok(Vector6::from_column_slice(&super::parse_numbers("--pose", text, &POSE)?))
}

/// Runs the subcommand.
pub fn run(args: &ViewArgs) -> Result<()> {
    let model = args.io.model()?;
    let mut scene = Scene::new(&model)?;
    let title;
    if let Some(path) = &args.simulation {
        for (t, x, tau) in simulation_frames(path)? {
            scene
                .push(&model, t, &x, tau.as_ref())
                .with_context(|| format!("{} at t = {t} s", path.display()))?;
        }
        let name =
            path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        title = format!("{}: {name}", model.kind().name());
    } else {
        let x = match &args.pose {
            Some(p) => parse_pose(p)?,
            None => model.home_pose(),
        };
        scene.push(&model, 0.0, &x, None).context("the pose to view")?;
        title = format!(
            "{} at {}",
            model.kind().name(),
            if args.pose.is_some() { "the given pose" } else { "home" }
        );
    }
    if let Some(path) = &args.workspace {
        scene.workspace = Some(workspace_map(path, args.color_by.as_deref(), args.label_by.as_deref())?);
    }
    let html = page(&scene, &title)?;
    args.io.write(|out| Ok(out.write_all(html.as_bytes())?))
}

/// The page of a run's records (for the demo), thinned to [`MAX_FRAMES`].
pub fn run_page(model: &Model, records: &[pardyn::simulate::Record], title: &str) -> Result<String> {
    let mut scene = Scene::new(model)?;
    let picked: Vec<&pardyn::simulate::Record> = thin(records.iter().collect(), MAX_FRAMES);
    for r in picked {
        scene.push(model, r.t, &r.state.x, Some(&r.tau))?;
    }
    page(&scene, title)
}
