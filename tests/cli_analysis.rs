//! The analysis commands through the real binary on every preset: `workspace` (files, the volume
//! against its own cells, the limits named), `capability` (the worst-direction force against the
//! inverse dynamics under that wrench), `check` (a trajectory within and beyond its limits, the
//! reported speed against differences of the inverse kinematics).

use std::collections::HashMap;

use assert_cmd::Command;
use nalgebra::{Matrix6, Vector6};
use tempfile::TempDir;

use super::common::{ClosedForm, GoughStewart, other_elbows};

const PRESETS: [&str; 4] = ["rcid", "hexaglide", "gough-stewart", "servo-hexapod"];

/// The capability and the inverse dynamics each solve with J_C once, through text: 1e-9 of the
/// force.
const SOLVES: f64 = 1e-9;

/// Central differences of the actuator positions at the trajectory's 10 ms sampling of smooth
/// quintic moves: a truncation error far below 1 % of the peak speed.
const SAMPLED_SPEED: f64 = 1e-2;

fn pardyn() -> Command {
    Command::cargo_bin("pardyn").expect("the binary is built")
}

/// The standard output of a successful run with `stdin`.
fn stdout_of(args: &[&str], stdin: String) -> String {
    let out = pardyn().args(args).write_stdin(stdin).assert().success().get_output().stdout.clone();
    String::from_utf8(out).unwrap()
}

/// The standard output and error of a failing run with `stdin`.
fn failure_of(args: &[&str], stdin: String) -> (String, String) {
    let out = pardyn().args(args).write_stdin(stdin).assert().failure().get_output().clone();
    (String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

fn rows(text: &str) -> Vec<HashMap<String, String>> {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
    r.records()
        .map(|rec| header.iter().cloned().zip(rec.unwrap().iter().map(str::to_owned)).collect())
        .collect()
}

fn num(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key].parse().unwrap_or_else(|_| panic!("`{key}` = `{}` is a number", row[key]))
}

fn value_after(summary: &str, key: &str) -> f64 {
    let line =
        summary.lines().find(|l| l.starts_with(key)).unwrap_or_else(|| panic!("no `{key}` in {summary}"));
    line[key.len()..].split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn workspace_writes_its_maps_on_every_preset() {
    let dir = TempDir::new().unwrap();
    for preset in PRESETS {
        let out = dir.path().join(preset);
        let step = pardyn::Model::preset(preset).unwrap().mechanism().characteristic_length / 5.0;
        pardyn()
            .args([
                "workspace",
                "--model",
                &format!("preset:{preset}"),
                "--output-dir",
                out.to_str().unwrap(),
            ])
            .args(["--step", &step.to_string(), "--force-limit", "1000", "--tilt-at"])
            .arg({
                let h = pardyn::Model::preset(preset).unwrap().home_pose();
                format!("{},{},{}", h[0], h[1], h[2])
            })
            .assert()
            .success();
        for f in [
            "workspace.csv",
            "summary.txt",
            "slices.png",
            "slices.svg",
            "capability.png",
            "tilt.csv",
            "tilt.png",
        ] {
            assert!(std::fs::metadata(out.join(f)).map(|m| m.len() > 0).unwrap_or(false), "{preset}: {f}");
        }
        let summary = std::fs::read_to_string(out.join("summary.txt")).unwrap();
        let cells = rows(&std::fs::read_to_string(out.join("workspace.csv")).unwrap());
        let usable = cells.iter().filter(|c| c["usable"] == "1").count();
        let volume = value_after(&summary, "volume:");
        let from_cells = usable as f64 * step.powi(3);
        assert!((volume - from_cells).abs() <= 1e-5 * from_cells, "{preset}: {volume} against {from_cells}");
        boundary_follows_the_verdicts(preset, &cells, step, &summary);
        let kinds = [
            "none",
            "reach",
            "stroke",
            "leg singularity",
            "joint lock",
            "wrong side of the base",
            "Euler singularity",
            "platform singularity",
            "conditioning",
            "not connected to home",
        ];
        for c in &cells {
            assert!(kinds.contains(&c["limit"].as_str()), "{preset}: limit `{}`", c["limit"]);
            assert_eq!(c["usable"] == "1", c["limit"] == "none", "{preset}");
            let legged = ["reach", "stroke", "leg singularity", "joint lock"].contains(&c["limit"].as_str());
            assert_eq!(legged, !c["limit_leg"].is_empty(), "{preset}: {c:?}");
            if c["usable"] == "1" {
                assert!(num(c, "condition") >= 1.0 && num(c, "force") > 0.0, "{preset}: {c:?}");
            }
        }
        assert!(cells.iter().any(|c| c["usable"] == "0"), "{preset}: the boundary cells outside are written");
        if preset == "gough-stewart" {
            the_gough_stewart_map_follows_its_geometry(&cells);
        }
        // The map shows in the 3D view by its limits and by κ (the cells outside have none).
        for colour in [&[][..], &["--color-by", "condition"][..]] {
            let page = out.join("map.html");
            let csv = out.join("workspace.csv");
            let mut args = vec!["view", "--model", &format!("preset:{preset}")]
                .into_iter()
                .map(String::from)
                .collect::<Vec<_>>();
            args.extend(
                ["--workspace", csv.to_str().unwrap(), "-o", page.to_str().unwrap()].map(String::from),
            );
            args.extend(colour.iter().map(|s| s.to_string()));
            pardyn().args(&args).assert().success();
            assert!(std::fs::metadata(&page).unwrap().len() > 0);
        }
    }
}

/// `inverse-dynamics` input: the pose `h` at rest, once per external wrench [F; M] on the
/// platform.
fn at_rest(h: &nalgebra::Vector6<f64>, wrenches: &[[f64; 6]]) -> String {
    let pose = h.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
    let mut text = String::from(
        "x,y,z,psi,theta,phi,dx,dy,dz,dpsi,dtheta,dphi,ddx,ddy,ddz,ddpsi,ddtheta,ddphi,fx,fy,fz,mx,my,mz\n",
    );
    for w in wrenches {
        let w = w.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
        text.push_str(&format!("{pose},0,0,0,0,0,0,0,0,0,0,0,0,{w}\n"));
    }
    text
}

/// The actuator forces of the `inverse-dynamics` output rows.
fn taus(text: &str) -> Vec<[f64; 6]> {
    rows(text).iter().map(|r| std::array::from_fn(|i| num(r, &format!("tau{}", i + 1)))).collect()
}

/// With `--hold-weight` the platform exerting the worst-direction force on its surroundings at
/// rest (the wrench −F u on the platform), or holding the payload at P, needs exactly the rating
/// at the named actuator, the weight included, and no more elsewhere. On these presets at home,
/// with ratings twice the weight's largest force, the opposite force stays within the ratings
/// (the weight helps it); that is a fact of these cases, not of every pose.
#[test]
fn capability_holding_the_weight_saturates_the_named_actuator() {
    for preset in PRESETS {
        let model = pardyn::Model::preset(preset).unwrap();
        let h = model.home_pose();
        let id = ["inverse-dynamics", "--model", &format!("preset:{preset}")];
        let weight = taus(&stdout_of(&id, at_rest(&h, &[[0.0; 6]])))[0];
        let limit = 2.0 * weight.iter().fold(0.0f64, |m, t| m.max(t.abs()));
        let pose = format!("x,y,z,psi,theta,phi\n{},{},{},{},{},{}\n", h[0], h[1], h[2], h[3], h[4], h[5]);
        let args = ["capability", "--model", &format!("preset:{preset}"), "--hold-weight", "--force-limit"];
        let row = &rows(&stdout_of(&[&args[..], &[&limit.to_string()]].concat(), pose))[0];
        let (f, leg) = (num(row, "force"), num(row, "force_leg") as usize);
        let u = [num(row, "force_ux"), num(row, "force_uy"), num(row, "force_uz")];
        let (mass, payload_leg) = (num(row, "payload"), num(row, "payload_leg") as usize);
        let g = model.gravity();
        let wrenches = [
            [-f * u[0], -f * u[1], -f * u[2], 0.0, 0.0, 0.0],
            [f * u[0], f * u[1], f * u[2], 0.0, 0.0, 0.0],
            [mass * g.x, mass * g.y, mass * g.z, 0.0, 0.0, 0.0],
        ];
        let tau = taus(&stdout_of(&id, at_rest(&h, &wrenches)));
        for (r, saturated) in [(0, leg), (2, payload_leg)] {
            let t = tau[r];
            assert!(
                (t[saturated - 1].abs() - limit).abs() <= SOLVES * limit,
                "{preset}: load {r}: actuator {saturated} needs {} of {limit}",
                t[saturated - 1]
            );
            for (i, t) in t.iter().enumerate() {
                assert!(
                    t.abs() <= limit * (1.0 + SOLVES),
                    "{preset}: load {r}: actuator {} needs {t}",
                    i + 1
                );
            }
        }
        let opposite = tau[1].iter().fold(0.0f64, |m, t| m.max(t.abs()));
        assert!(
            opposite < limit * (1.0 - SOLVES),
            "{preset}: the opposite force needs {opposite} of {limit}"
        );
        assert!(mass > 0.0 && f > 0.0, "{preset}: payload {mass} kg, force {f} N");
    }
    let (_, e) = failure_of(
        &["capability", "--model", "preset:rcid", "--hold-weight", "--speed-limit", "1"],
        "x,y,z,psi,theta,phi\n0,0,0.1,0,0,0\n".into(),
    );
    assert!(e.contains("--hold-weight") && e.contains("give --force-limit"), "{e}");
}

/// The worst-direction force, and the worst-direction moment, each applied as a wrench, need
/// exactly the limit at the named actuator and no more elsewhere: the difference of the inverse
/// dynamics with and without it.
#[test]
fn capability_force_saturates_the_named_actuator() {
    for preset in PRESETS {
        let model = pardyn::Model::preset(preset).unwrap();
        let h = model.home_pose();
        let pose = format!("x,y,z,psi,theta,phi\n{},{},{},{},{},{}\n", h[0], h[1], h[2], h[3], h[4], h[5]);
        let row = &rows(&stdout_of(
            &["capability", "--model", &format!("preset:{preset}"), "--force-limit", "500"],
            pose,
        ))[0];
        // The force through P, and the moment about P (applied as a pure moment).
        for (name, at) in [("force", 0), ("moment", 3)] {
            let f = num(row, name);
            let u = ["_ux", "_uy", "_uz"].map(|s| num(row, &format!("{name}{s}")));
            let leg = num(row, &format!("{name}_leg")) as usize;
            let mut wrench = [0.0; 6];
            (0..3).for_each(|k| wrench[at + k] = f * u[k]);
            let input = at_rest(&h, &[[0.0; 6], wrench]);
            let r = rows(&stdout_of(&["inverse-dynamics", "--model", &format!("preset:{preset}")], input));
            let dtau: Vec<f64> = (1..=6)
                .map(|i| (num(&r[1], &format!("tau{i}")) - num(&r[0], &format!("tau{i}"))).abs())
                .collect();
            assert!(
                (dtau[leg - 1] - 500.0).abs() <= SOLVES * 500.0,
                "{preset}: the {name}: actuator {leg} needs {}",
                dtau[leg - 1]
            );
            for (i, d) in dtau.iter().enumerate() {
                assert!(
                    *d <= 500.0 * (1.0 + SOLVES),
                    "{preset}: the {name}: actuator {} needs {d} > 500",
                    i + 1
                );
            }
        }
        assert!(num(row, "condition") >= 1.0 && num(row, "leg_measure") > 0.0);
    }
}

#[test]
fn check_plots_the_margins_of_a_run_that_fails() {
    let dir = TempDir::new().unwrap();
    let tour = dir.path().join("tour.csv");
    let model = "preset:gough-stewart";
    pardyn().args(["trajectory", "--model", model, "-o", tour.to_str().unwrap()]).assert().success();
    let plots = dir.path().join("plots");
    // The tour needs 0.62 m/s: a 0.5 m/s rating fails the check, and the plot is still drawn.
    pardyn()
        .args(["check", "--model", model, "-i", tour.to_str().unwrap(), "--speed-limit", "0.5"])
        .args(["--force-limit", "8000", "--plot", plots.to_str().unwrap()])
        .assert()
        .failure();
    let png = std::fs::read(plots.join("check.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(plots.join("check.svg")).unwrap();
    for panel in ["conditioning index", "place in the stroke", "speed over its limit", "force over its limit"]
    {
        assert!(svg.contains(panel), "{panel}");
    }
}

#[test]
fn check_passes_a_tour_and_names_the_speed_it_exceeds() {
    let dir = TempDir::new().unwrap();
    for preset in PRESETS {
        let model = format!("preset:{preset}");
        let tour = dir.path().join(format!("{preset}.csv"));
        pardyn().args(["trajectory", "--model", &model, "-o", tour.to_str().unwrap()]).assert().success();
        let report = stdout_of(
            &["check", "--model", &model, "-i", tour.to_str().unwrap(), "--speed-limit", "1000"],
            String::new(),
        );
        assert!(report.contains("verdict: within every limit"), "{report}");
        // "largest speed: leg 4, 0.622 m/s, 0.1 % of its limit at line …"
        let reported: f64 = report
            .lines()
            .find(|l| l.starts_with("largest speed"))
            .and_then(|l| l.split(", ").nth(1))
            .and_then(|s| s.split_whitespace().next())
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{report}"));
        // The peak |q̇| by central differences of the actuator positions along the tour.
        let l = rows(&stdout_of(
            &["inverse-kinematics", "--model", &model, "-i", tour.to_str().unwrap()],
            String::new(),
        ));
        let mut peak: f64 = 0.0;
        for k in 1..l.len() - 1 {
            let dt = num(&l[k + 1], "t") - num(&l[k - 1], "t");
            for i in 1..=6 {
                let key = format!("l{i}");
                peak = peak.max(((num(&l[k + 1], &key) - num(&l[k - 1], &key)) / dt).abs());
            }
        }
        assert!(
            (reported - peak).abs() <= SAMPLED_SPEED * peak,
            "{preset}: {reported} against {peak} from differences"
        );
        // A limit just under the peak fails, naming the leg and the line.
        let limit = 0.9 * peak;
        let args =
            ["check", "--model", &model, "-i", tour.to_str().unwrap(), "--speed-limit", &limit.to_string()];
        let (_, message) = failure_of(&args, String::new());
        assert!(message.contains("of its speed limit at line"), "{message}");
    }
}

/// `forward-kinematics --all` through the binary: home is solution 1 on the model's branch, every
/// row on the branch gives the input back through `inverse-kinematics`, and the input columns
/// pass through on every row.
#[test]
fn forward_kinematics_all_writes_every_mode() {
    for preset in PRESETS {
        let model = pardyn::Model::preset(preset).unwrap();
        let h = model.home_pose();
        let q = pardyn::inverse_kinematics(&model, &h).unwrap();
        let input =
            format!("id,l1,l2,l3,l4,l5,l6\nhome,{},{},{},{},{},{}\n", q[0], q[1], q[2], q[3], q[4], q[5]);
        let text = stdout_of(&["forward-kinematics", "--all", "--model", &format!("preset:{preset}")], input);
        let modes = rows(&text);
        assert!(modes.len() >= 2, "{preset}: {text}");
        assert!(modes.iter().all(|m| m["id"] == "home"), "{preset}: the input columns pass through");
        let first = &modes[0];
        assert_eq!((num(first, "solution"), num(first, "branch_ok")), (1.0, 1.0), "{preset}");
        for (k, name) in ["x", "y", "z", "psi", "theta", "phi"].iter().enumerate() {
            assert!((num(first, name) - h[k]).abs() < 1e-9, "{preset}: solution 1 is home");
        }
        let on_branch: Vec<&HashMap<String, String>> =
            modes.iter().filter(|m| m["branch_ok"] == "1").collect();
        let poses: String = std::iter::once("x,y,z,psi,theta,phi\n".to_string())
            .chain(on_branch.iter().map(|m| {
                format!("{},{},{},{},{},{}\n", m["x"], m["y"], m["z"], m["psi"], m["theta"], m["phi"])
            }))
            .collect();
        let back = pardyn()
            .args(["inverse-kinematics", "--model", &format!("preset:{preset}"), "--on-error", "skip"])
            .write_stdin(poses)
            .output()
            .unwrap();
        for row in rows(&String::from_utf8(back.stdout).unwrap()) {
            for i in 0..6 {
                let l = num(&row, &format!("l{}", i + 1));
                assert!(
                    (l - q[i]).abs() <= 1e-8 * q[i].abs().max(1.0),
                    "{preset}: l{} = {l}, not {}",
                    i + 1,
                    q[i]
                );
            }
        }
    }
}

/// A forward kinematics mode's legs against the lengths it was given: the homotopy's solutions
/// are refined by Newton to the doubles' rounding of lengths near 2 m.
const MODE_LENGTHS: f64 = 1e-9;

/// `forward-kinematics --all` on the Gough–Stewart away from home, every mode (above and below the
/// base) against the test's own geometry: its leg lengths |x + R p_i − b_i| the six given, its
/// `condition` the σ_max/σ_min of J_C D built here, its `residual` within the lengths' rounding,
/// and the solutions numbered 1, 2, … in order.
#[test]
fn every_forward_kinematics_mode_has_the_given_lengths_and_its_conditioning() {
    let gs = GoughStewart::new();
    let x = Vector6::new(0.05, -0.03, 1.65, 0.1, -0.05, 0.08);
    let q = gs.lengths(&x);
    let input = format!("l1,l2,l3,l4,l5,l6\n{},{},{},{},{},{}\n", q[0], q[1], q[2], q[3], q[4], q[5]);
    let modes = rows(&stdout_of(&["forward-kinematics", "--all", "--model", "preset:gough-stewart"], input));
    assert!(modes.len() >= 8, "{} modes", modes.len());
    for (k, m) in modes.iter().enumerate() {
        assert_eq!(num(m, "solution"), (k + 1) as f64, "the solutions in order");
        let pose = Vector6::from_fn(|i, _| num(m, ["x", "y", "z", "psi", "theta", "phi"][i]));
        let l = gs.lengths(&pose);
        assert!((l - q).amax() <= MODE_LENGTHS * q.amax(), "mode {}: lengths {l} for {q}", k + 1);
        assert!(num(m, "residual") <= MODE_LENGTHS * q.amax(), "mode {}: residual {}", k + 1, m["residual"]);
        let kappa = gs.condition(&pose);
        assert!(
            (num(m, "condition") - kappa).abs() <= SOLVES * kappa,
            "mode {}: condition {} written, {kappa} from its lines",
            k + 1,
            m["condition"]
        );
    }
}

/// A two-parameter sweep through the binary: one row per design of the grid in order, the
/// as-built design's volume against `pardyn workspace` at a like grid, and the plots.
/// The sweep on every preset: three base radii, each design valid with its metrics, in the
/// grid's order, and the plots.
#[test]
fn sweep_runs_on_every_preset() {
    let dir = TempDir::new().unwrap();
    for preset in PRESETS {
        let out = dir.path().join(preset);
        pardyn()
            .args(["sweep", "--model", &format!("preset:{preset}"), "--cells", "3000"])
            .args(["-o", out.to_str().unwrap(), "--vary", "base_radius=0.9:1.1:3", "--force-limit", "8000"])
            .assert()
            .success();
        let designs = rows(&std::fs::read_to_string(out.join("sweep.csv")).unwrap());
        assert_eq!(designs.len(), 3, "{preset}");
        for (d, b) in designs.iter().zip([0.9, 1.0, 1.1]) {
            assert!((num(d, "base_radius") - b).abs() < 1e-12, "{preset}: {d:?}");
            assert_eq!(d["valid"], "1", "{preset}: {d:?}");
            assert!(num(d, "volume") > 0.0 && num(d, "force_min") > 0.0, "{preset}: {d:?}");
            assert!(num(d, "condition_worst") >= num(d, "condition_home"), "{preset}: {d:?}");
        }
        for f in ["sweep.png", "sweep.svg", "summary.txt"] {
            assert!(std::fs::metadata(out.join(f)).is_ok_and(|m| m.len() > 0), "{preset}: {f}");
        }
    }
}

#[test]
fn sweep_writes_every_design_of_the_grid() {
    let dir = TempDir::new().unwrap();
    let out = dir.path().join("sweep");
    pardyn()
        .args([
            "sweep",
            "--model",
            "preset:gough-stewart",
            "--cells",
            "8000",
            "--output-dir",
            out.to_str().unwrap(),
        ])
        .args([
            "--vary",
            "base_radius=0.9:1.1:3",
            "--vary",
            "platform_radius=1:1.2:2",
            "--force-limit",
            "8000",
        ])
        .assert()
        .success();
    let designs = rows(&std::fs::read_to_string(out.join("sweep.csv")).unwrap());
    assert_eq!(designs.len(), 6);
    let expected = [(0.9, 1.0), (0.9, 1.2), (1.0, 1.0), (1.0, 1.2), (1.1, 1.0), (1.1, 1.2)];
    for (d, (b, p)) in designs.iter().zip(expected) {
        assert!((num(d, "base_radius") - b).abs() < 1e-12 && (num(d, "platform_radius") - p).abs() < 1e-12);
        assert_eq!(d["valid"], "1", "{d:?}");
        assert!(
            num(d, "volume") > 0.0
                && num(d, "force_min") > 0.0
                && num(d, "condition_worst") >= num(d, "condition_home")
        );
        assert!(num(d, "volume_bound") > 0.0);
    }
    for f in ["sweep.png", "sweep.svg", "summary.txt"] {
        assert!(std::fs::metadata(out.join(f)).map(|m| m.len() > 0).unwrap_or(false), "{f}");
    }
    // The summary names the design of the largest volume in the table, that volume and its
    // worst conditioning (written to six digits).
    let summary = std::fs::read_to_string(out.join("summary.txt")).unwrap();
    let line = summary.lines().find_map(|l| l.strip_prefix("largest workspace: ")).expect("the largest");
    let best = designs.iter().max_by(|a, b| num(a, "volume").total_cmp(&num(b, "volume"))).unwrap();
    let volume: f64 = line.split(' ').next().unwrap().parse().unwrap();
    assert!((volume - num(best, "volume")).abs() <= 1e-5 * volume, "{line} against {best:?}");
    let worst: f64 = line.rsplit(' ').next().unwrap().parse().unwrap();
    assert!((worst - num(best, "condition_worst")).abs() <= 1e-5 * worst, "{line} against {best:?}");
    let at = line.split(" at ").nth(1).unwrap().split(';').next().unwrap();
    for pair in at.split(", ") {
        let (name, value) = pair.split_once(" = ").unwrap();
        let value: f64 = value.parse().unwrap();
        assert!((value - num(best, name)).abs() < 1e-12, "{line}: {name} against {best:?}");
    }
    // The as-built design (1, 1) against the workspace command: within both bounds.
    let built = &designs[2];
    let (volume, bound) = workspace_volume("preset:gough-stewart", &dir.path().join("ws"));
    assert!(
        (num(built, "volume") - volume).abs() <= num(built, "volume_bound") + bound,
        "{} against {volume}",
        num(built, "volume")
    );
    // The design (1.1, 1.2) against the commands on its own model file, the base joints' and the
    // platform joints' distances from the axis scaled here by 1.1 and 1.2: its volume within both
    // bounds of the workspace's, and the conditioning index at home the capability's there.
    let varied = &designs[5];
    let mut spec = pardyn::Model::preset("gough-stewart").unwrap().spec().clone();
    for leg in spec.legs.as_mut().unwrap() {
        let scaled = |p: [f64; 3], s: f64| [s * p[0], s * p[1], p[2]];
        leg.base = leg.base.map(|b| scaled(b, 1.1));
        leg.platform = leg.platform.map(|p| scaled(p, 1.2));
    }
    let model = pardyn::Model::from_spec(&spec).unwrap();
    let file = dir.path().join("varied.toml");
    std::fs::write(&file, spec.to_toml()).unwrap();
    let (volume, bound) = workspace_volume(file.to_str().unwrap(), &dir.path().join("ws-varied"));
    assert!(
        (num(varied, "volume") - volume).abs() <= num(varied, "volume_bound") + bound,
        "the varied design: {} against {volume}",
        num(varied, "volume")
    );
    let h = model.home_pose();
    let home = format!("x,y,z,psi,theta,phi\n{},{},{},{},{},{}\n", h[0], h[1], h[2], h[3], h[4], h[5]);
    let at_home = &rows(&stdout_of(&["capability", "--model", file.to_str().unwrap()], home))[0];
    assert!(
        (num(varied, "condition_home") - num(at_home, "condition")).abs()
            <= SOLVES * num(at_home, "condition"),
        "the varied design's conditioning at home: {} against {}",
        num(varied, "condition_home"),
        num(at_home, "condition")
    );
    // Its worst conditioning and smallest worst-direction force over its workspace, recomputed
    // cell by cell in closed form (`ClosedForm` of the varied file) over the cells that the map
    // of that design on the sweep's grid (about 8000 cells) finds usable: κ from J_C D, and the
    // force min_i τ_max / ‖row i of (J_C D)⁻ᵀ, its force columns‖ (D leaves them as they are).
    use pardyn::analysis::{Criteria, workspace};
    let criteria = Criteria::default();
    let o = [nalgebra::Vector3::new(h[3], h[4], h[5])];
    let grid = workspace::grid_of_about(&model, &o, &criteria, 8000.0).unwrap();
    let (map, _) = workspace::map(&model, &grid, &o, &criteria)
        .unwrap()
        .connected_to(&nalgebra::Vector3::new(h[0], h[1], h[2]));
    let closed = ClosedForm::of(&model);
    let (mut kappa, mut force, mut usable) = (0.0_f64, f64::INFINITY, 0);
    for n in (0..map.cells.len()).filter(|&n| map.usable(n)) {
        usable += 1;
        let p = grid.centre(grid.cell(n));
        let x = Vector6::new(p.x, p.y, p.z, h[3], h[4], h[5]);
        kappa = kappa.max(closed.condition(&x));
        let a = closed.scaled_rate_map(&x).transpose().try_inverse().unwrap();
        for i in 0..6 {
            force = force.min(8000.0 / a.fixed_view::<1, 3>(i, 0).norm());
        }
    }
    assert!(usable > 100, "{usable} usable cells");
    for (name, want) in [("condition_worst", kappa), ("force_min", force)] {
        assert!(
            (num(varied, name) - want).abs() <= SOLVES * want,
            "the varied design's {name}: {} against {want} over its {usable} usable cells",
            num(varied, name)
        );
    }
}

/// The `boundary` column of `workspace.csv` from the `usable` verdicts of the cells written (a
/// cell not written is unusable): a usable cell is on the boundary where a face neighbour is
/// unusable and not where all six are usable (then none of its faces is the grid's edge either);
/// an unusable cell is written only as a boundary cell, beside a usable one. The summary's bound
/// is the boundary cells' volume, and its count of what limits the workspace that of the
/// unusable cells written, by limit and leg.
fn boundary_follows_the_verdicts(preset: &str, cells: &[HashMap<String, String>], step: f64, summary: &str) {
    // Each cell's grid index from the lowest centre written (centres are half a step off the
    // grid's corner, so they are counted from a centre, not divided as they are).
    let low = ["x", "y", "z"].map(|k| cells.iter().map(|c| num(c, k)).fold(f64::INFINITY, f64::min));
    let at = |c: &HashMap<String, String>| -> [i64; 3] {
        let p = ["x", "y", "z"].map(|k| num(c, k));
        std::array::from_fn(|a| ((p[a] - low[a]) / step).round() as i64)
    };
    let usable: HashMap<[i64; 3], bool> = cells.iter().map(|c| (at(c), c["usable"] == "1")).collect();
    assert_eq!(usable.len(), cells.len(), "{preset}: one row per cell");
    let mut boundary = 0;
    for c in cells {
        let k = at(c);
        let neighbours: Vec<bool> = (0..3)
            .flat_map(|axis| {
                [-1, 1].map(|d| {
                    let mut n = k;
                    n[axis] += d;
                    usable.get(&n).copied().unwrap_or(false)
                })
            })
            .collect();
        let on = c["boundary"] == "1";
        boundary += usize::from(on);
        if usable[&k] {
            if neighbours.iter().any(|u| !u) {
                assert!(on, "{preset}: a usable cell beside an unusable one is on the boundary: {c:?}");
            } else {
                assert!(!on, "{preset}: a usable cell among usable ones is inside: {c:?}");
            }
        } else {
            assert!(
                on && neighbours.iter().any(|&u| u),
                "{preset}: an unusable cell written beside no usable one: {c:?}"
            );
        }
    }
    let line = summary.lines().find(|l| l.starts_with("volume:")).unwrap();
    let bound: f64 =
        line.split("boundary cells ").nth(1).unwrap().split_whitespace().next().unwrap().parse().unwrap();
    let expected = boundary as f64 * step.powi(3);
    assert!(
        (bound - expected).abs() <= 1e-5 * expected,
        "{preset}: boundary bound {bound} against {expected}"
    );
    // "what limits the N boundary cells outside the workspace:", then "  LIMIT[ leg I]: COUNT (…)":
    // the unusable cells written, by their `limit` and `limit_leg`.
    let mut outside: HashMap<String, usize> = HashMap::new();
    for c in cells.iter().filter(|c| c["usable"] == "0") {
        let key = match c["limit_leg"].as_str() {
            "" => c["limit"].clone(),
            leg => format!("{} leg {leg}", c["limit"]),
        };
        *outside.entry(key).or_default() += 1;
    }
    let mut lines = summary.lines().skip_while(|l| !l.starts_with("what limits the "));
    let head = lines.next().unwrap_or_else(|| panic!("{preset}: no limits in the summary\n{summary}"));
    let total: usize = head.split_whitespace().nth(3).unwrap().parse().unwrap();
    assert_eq!(total, outside.values().sum::<usize>(), "{preset}: {head}");
    let mut listed: HashMap<String, usize> = HashMap::new();
    for l in lines.take_while(|l| l.starts_with("  ")) {
        let (limit, rest) = l.trim().rsplit_once(": ").unwrap();
        listed.insert(limit.to_string(), rest.split_whitespace().next().unwrap().parse().unwrap());
    }
    assert_eq!(listed, outside, "{preset}: the summary's limits against the cells outside\n{summary}");
}

/// `pardyn workspace --model MODEL` into `out`: the volume its summary gives and the bound on its
/// boundary cells (the `volume:` line's `boundary cells …`).
fn workspace_volume(model: &str, out: &std::path::Path) -> (f64, f64) {
    pardyn().args(["workspace", "--model", model, "--output-dir", out.to_str().unwrap()]).assert().success();
    let summary = std::fs::read_to_string(out.join("summary.txt")).unwrap();
    let line = summary.lines().find(|l| l.starts_with("volume:")).unwrap();
    let bound =
        line.split("boundary cells ").nth(1).unwrap().split_whitespace().next().unwrap().parse().unwrap();
    (value_after(&summary, "volume:"), bound)
}

/// The Gough–Stewart's map against its leg lengths |p + R p_i − b_i| at each cell (the home
/// orientation), from the file's geometry: a cell stopped by a stroke names a leg outside its
/// stroke, and a usable cell has every leg inside, its `condition` the σ_max/σ_min of J_C D built
/// from those legs, and its `force` and `moment` the `capability` command's at its pose (with the
/// workspace run's 1000 N limit).
fn the_gough_stewart_map_follows_its_geometry(cells: &[HashMap<String, String>]) {
    let model = pardyn::Model::preset("gough-stewart").unwrap();
    let legs = model.spec().legs.clone().unwrap();
    let (gs, h) = (GoughStewart::new(), model.home_pose());
    let mut stopped = 0;
    for c in cells {
        let x = Vector6::new(num(c, "x"), num(c, "y"), num(c, "z"), h[3], h[4], h[5]);
        let l = gs.lengths(&x);
        let inside: Vec<bool> = legs
            .iter()
            .enumerate()
            .map(|(i, leg)| {
                let [lo, hi] = leg.stroke.unwrap();
                lo <= l[i] && l[i] <= hi
            })
            .collect();
        if c["limit"] == "stroke" {
            let leg: usize = c["limit_leg"].parse().unwrap();
            assert!(!inside[leg - 1], "a cell stopped by leg {leg}'s stroke, which it is within: {c:?}");
            stopped += 1;
        }
        if c["usable"] == "1" {
            assert!(inside.iter().all(|&i| i), "a usable cell with a leg out of its stroke: {c:?}");
            let kappa = gs.condition(&x);
            assert!((num(c, "condition") - kappa).abs() <= SOLVES * kappa, "condition {kappa} at {c:?}");
        }
    }
    assert!(stopped > 10, "the strokes stop {stopped} cells");
    let usable: Vec<&HashMap<String, String>> = cells.iter().filter(|c| c["usable"] == "1").collect();
    let poses: String = std::iter::once("x,y,z,psi,theta,phi\n".to_string())
        .chain(
            usable.iter().map(|c| format!("{},{},{},{},{},{}\n", c["x"], c["y"], c["z"], h[3], h[4], h[5])),
        )
        .collect();
    let capability =
        rows(&stdout_of(&["capability", "--model", "preset:gough-stewart", "--force-limit", "1000"], poses));
    for (c, at) in usable.iter().zip(&capability) {
        for name in ["force", "moment"] {
            let (map, cap) = (num(c, name), num(at, name));
            assert!(
                (map - cap).abs() <= SOLVES * cap,
                "{name}: {map} in the map, {cap} by capability at {c:?}"
            );
        }
    }
}

/// A preset's model file with a `[limits]` section appended.
fn with_limits(dir: &TempDir, preset: &str, limits: &str) -> String {
    let path = dir.path().join(format!("{preset}-limits.toml"));
    let text = format!("{}\n[limits]\n{limits}\n", pardyn::model::preset_text(preset).unwrap());
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

/// The model file's `[limits]` stand in for every flag not given, and a flag replaces the file's
/// value: the same columns and numbers as the flags alone.
#[test]
fn capability_takes_the_model_files_ratings_where_no_flag_gives_them() {
    let dir = TempDir::new().unwrap();
    for preset in ["gough-stewart", "servo-hexapod"] {
        let h = pardyn::Model::preset(preset).unwrap().home_pose();
        let pose = format!("x,y,z,psi,theta,phi\n{},{},{},{},{},{}\n", h[0], h[1], h[2], h[3], h[4], h[5]);
        let file = with_limits(
            &dir,
            preset,
            "force = 500.0\nspeed = [0.2, 0.2, 0.2, 0.2, 0.2, 0.25]\nresolution = 1e-6",
        );
        let preset_model = format!("preset:{preset}");
        let flags = |force: &str| {
            stdout_of(
                &["capability", "--model", &preset_model, "--force-limit", force]
                    .into_iter()
                    .chain(["--speed-limit", "0.2,0.2,0.2,0.2,0.2,0.25", "--resolution", "1e-6"])
                    .collect::<Vec<_>>(),
                pose.clone(),
            )
        };
        let from_file = stdout_of(&["capability", "--model", &file], pose.clone());
        assert_eq!(from_file, flags("500"), "{preset}: the file's ratings");
        assert!(from_file.contains("position_error") && from_file.contains("angular_speed"));
        let replaced = stdout_of(&["capability", "--model", &file, "--force-limit", "700"], pose.clone());
        assert_eq!(replaced, flags("700"), "{preset}: a flag replaces the file's force");
        assert_ne!(replaced, from_file);
        // --hold-weight finds its force rating in the file.
        let held = stdout_of(&["capability", "--model", &file, "--hold-weight"], pose.clone());
        assert!(rows(&held)[0].contains_key("payload"), "{held}");
    }
}

/// `check` compares a trajectory with the file's ratings where the trajectory has the columns
/// they need, and says which it could not check; a flag without its columns is an error.
#[test]
fn check_uses_the_model_files_ratings_and_says_which_it_cannot_check() {
    let dir = TempDir::new().unwrap();
    let preset = "gough-stewart";
    let tour = dir.path().join("tour.csv");
    pardyn()
        .args(["trajectory", "--model", &format!("preset:{preset}"), "-o", tour.to_str().unwrap()])
        .assert()
        .success();
    let tour = tour.to_str().unwrap();
    // The tour needs 0.62 m/s (check_passes_a_tour_and_names_the_speed_it_exceeds).
    let slow = with_limits(&dir, preset, "speed = 0.5\nforce = 1e6");
    let (report, message) = failure_of(&["check", "--model", &slow, "-i", tour], String::new());
    assert!(message.contains("of its speed limit at line"), "{message}");
    assert!(report.contains("largest force"), "the file's force is checked too: {report}");
    let fast = with_limits(&dir, preset, "speed = 1000.0\nforce = 1e6");
    let report = stdout_of(&["check", "--model", &fast, "-i", tour], String::new());
    assert!(report.contains("verdict: within every limit"), "{report}");
    // Poses alone: the file's ratings are named as not checked, a flag's needs its columns.
    let h = pardyn::Model::preset(preset).unwrap().home_pose();
    let poses = format!("x,y,z,psi,theta,phi\n{},{},{},{},{},{}\n", h[0], h[1], h[2], h[3], h[4], h[5]);
    let report = stdout_of(&["check", "--model", &fast], poses.clone());
    for name in ["speed", "force"] {
        assert!(
            report.contains(&format!("{name} not checked against the model file's [limits]")),
            "{report}"
        );
    }
    assert!(report.contains("verdict: within every limit"), "{report}");
    let (_, message) = failure_of(&["check", "--model", &fast, "--speed-limit", "1000"], poses);
    assert!(message.contains("--speed-limit needs the columns dx..dphi"), "{message}");
}

/// `check`'s report can lose one digit of the six it prints (`readable`): 1e-5 of the value.
const REPORTED: f64 = 1e-5;

/// J_E by central differences of the closed-form leg lengths with a step of 1e-6 (m, rad): a
/// truncation error of order h² times the third derivative, about 1e-11 of these lengths, and the
/// rounding of 1e-16 m / 1e-6; the forces solved with it and Lagrange's to 1e-8 relative.
const DIFFERENCED_JACOBIAN: f64 = 1e-8;

/// The value of `key: …` or `key …` in `check`'s report line that starts with `start`, and the
/// report's data line (`at line N`).
fn reported(report: &str, start: &str, after: &str) -> (f64, u64) {
    let line =
        report.lines().find(|l| l.trim_start().starts_with(start)).unwrap_or_else(|| panic!("{report}"));
    let value =
        line.split(after).nth(1).and_then(|s| s.split([' ', ',']).next()).and_then(|v| v.parse().ok());
    let at =
        line.split("at line ").nth(1).and_then(|s| s.split_whitespace().next()).and_then(|v| v.parse().ok());
    match (value, at) {
        (Some(v), Some(a)) => (v, a),
        _ => panic!("no value after `{after}` in `{line}`"),
    }
}

/// `check` on a model's tour against the same quantities computed in the test without the
/// library's kinematics or dynamics ([`ClosedForm`]): the actuator coordinates in closed form from
/// the file's geometry (the elbow's root), the conditioning index as the SVD's σ_max/σ_min of
/// J_C D, each leg's Type-I measure, and the actuator forces from Lagrange's equations
/// (`pardyn::lagrange`, automatic differentiation of the energies) through J_E by central
/// differences of the closed-form coordinates. Each worst value and the line it is at. On the
/// three types: the Gough–Stewart as shipped, and the Hexaglide and the servo hexapod skewed,
/// with some legs on the other elbow (`common::other_elbows`).
#[test]
fn check_reports_the_worst_values_that_an_independent_computation_finds() {
    check_against_closed_forms("gough-stewart", pardyn::Model::preset("gough-stewart").unwrap());
}

#[test]
fn check_reports_the_worst_values_on_a_hexaglide_with_mixed_elbows() {
    check_against_closed_forms("hexaglide, legs 1 and 4 flipped", other_elbows("hexaglide", &[1, 4], false));
}

#[test]
fn check_reports_the_worst_values_on_a_servo_hexapod_with_mixed_elbows() {
    check_against_closed_forms(
        "servo hexapod, legs 2, 4, 6 flipped",
        other_elbows("servo-hexapod", &[2, 4, 6], false),
    );
}

fn check_against_closed_forms(name: &str, model: pardyn::Model) {
    let dir = TempDir::new().unwrap();
    let closed = ClosedForm::of(&model);
    let lengths = |x: &Vector6<f64>| closed.q(x);
    let given = dir.path().join("given.toml");
    std::fs::write(&given, model.spec().to_toml()).unwrap();
    // Every fifth row of the tour: poses, rates and accelerations.
    let tour = dir.path().join("tour.csv");
    pardyn()
        .args(["trajectory", "--model", given.to_str().unwrap(), "-o", tour.to_str().unwrap()])
        .assert()
        .success();
    let text = std::fs::read_to_string(&tour).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let kept: Vec<&str> = lines.step_by(5).collect();
    let column = |r: &HashMap<String, String>, names: [&str; 6]| Vector6::from_fn(|k, _| num(r, names[k]));
    let pose = |r: &HashMap<String, String>| column(r, ["x", "y", "z", "psi", "theta", "phi"]);
    let rate = |r: &HashMap<String, String>| column(r, ["dx", "dy", "dz", "dpsi", "dtheta", "dphi"]);
    // Leg 1's speed by central differences of its length along the row's rate; the rows where it
    // extends at more than a third of its top speed left out, so that its fastest motion is
    // backwards (the tour's moves are symmetric: a check that drops the sign of a speed sees it
    // only then).
    let leg_one = |r: &HashMap<String, String>| {
        let h = 1e-6;
        (lengths(&(pose(r) + rate(r) * h))[0] - lengths(&(pose(r) - rate(r) * h))[0]) / (2.0 * h)
    };
    let all = rows(&format!("{header}\n{}\n", kept.join("\n")));
    let top = all.iter().map(|r| leg_one(r).abs()).fold(0.0, f64::max);
    let (kept, table): (Vec<&str>, Vec<HashMap<String, String>>) =
        kept.into_iter().zip(all).filter(|(_, r)| leg_one(r) <= top / 3.0).unzip();
    let input = dir.path().join("sampled.csv");
    std::fs::write(&input, format!("{header}\n{}\n", kept.join("\n"))).unwrap();
    // The strokes' ends moved to 3 mm (or mrad) below the shortest and 2 mm above the longest
    // each leg gets on the tour, so that every leg comes nearer each end somewhere.
    let mut spec = model.spec().clone();
    let mut strokes = Vec::new();
    for (i, leg) in spec.legs.as_mut().unwrap().iter_mut().enumerate() {
        let q = table.iter().map(|r| lengths(&pose(r))[i]);
        let (shortest, longest) =
            q.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let stroke = [shortest - 3e-3, longest + 2e-3];
        leg.stroke = Some(stroke);
        strokes.push(stroke);
    }
    let model = pardyn::Model::from_spec(&spec).unwrap();
    let model_file = dir.path().join("tight.toml");
    std::fs::write(&model_file, spec.to_toml()).unwrap();
    let (mut kappa, mut measure) = ((0.0, 0), (f64::INFINITY, 0));
    let mut measure_leg = 0;
    // Each row's actuator speeds J_E ẋ and forces, for the limits below.
    let (mut speeds, mut forces) = (Vec::new(), Vec::new());
    let mut margin = [(f64::INFINITY, 0u64); 6];
    let mut upper = 0;
    for (k, r) in table.iter().enumerate() {
        let line = k as u64 + 2; // the header is line 1
        let x = pose(r);
        let x_dot = rate(r);
        let x_ddot = column(r, ["ddx", "ddy", "ddz", "ddpsi", "ddtheta", "ddphi"]);
        let l = lengths(&x);
        let c = closed.condition(&x);
        let mu = closed.measure(&x, &strokes);
        if c > kappa.0 {
            kappa = (c, line);
        }
        for i in 0..6 {
            let [lo, hi] = strokes[i];
            if mu[i] < measure.0 {
                (measure, measure_leg) = ((mu[i], line), i + 1);
            }
            let m = (l[i] - lo).min(hi - l[i]);
            if m < margin[i].0 {
                margin[i] = (m, line);
            }
            upper += usize::from(hi - l[i] < l[i] - lo);
        }
        let h = 1e-6;
        let j_e = Matrix6::from_fn(|i, c| {
            let e = Vector6::from_fn(|k, _| if k == c { h } else { 0.0 });
            (lengths(&(x + e))[i] - lengths(&(x - e))[i]) / (2.0 * h)
        });
        let generalized = pardyn::lagrange::dynamics(&model, &x, &x_dot, &x_ddot).unwrap().force;
        forces.push(j_e.transpose().lu().solve(&generalized).unwrap());
        speeds.push(j_e * x_dot);
    }
    // Six limits, each leg its own, chosen so that the worst ratio is not the largest value: the
    // speed's worst leg 1's fastest motion backwards, its limit 1.25 times that speed and the
    // others 4 times their legs' fastest; the force's worst the leg whose largest force is the
    // smallest, its limit 1.25 times it and the others 4 times their largest. The worst (ratio,
    // line) and leg of each, as the report must name them.
    let peak =
        |values: &[Vector6<f64>], i: usize, sign: f64| values.iter().map(|v| sign * v[i]).fold(0.0, f64::max);
    let largest = |values: &[Vector6<f64>], i: usize| values.iter().map(|v| v[i].abs()).fold(0.0, f64::max);
    let backwards = 0;
    assert!(peak(&speeds, 0, -1.0) > 2.0 * peak(&speeds, 0, 1.0), "{name}: leg 1 is fastest backwards");
    let weakest = (0..6).min_by(|&a, &b| largest(&forces, a).total_cmp(&largest(&forces, b))).unwrap();
    let limits = |values: &[Vector6<f64>], chosen: usize| -> Vector6<f64> {
        Vector6::from_fn(|i, _| if i == chosen { 1.25 } else { 4.0 } * largest(values, i))
    };
    let (speed_limit, force_limit) = (limits(&speeds, backwards), limits(&forces, weakest));
    let worst = |values: &[Vector6<f64>], limit: &Vector6<f64>| {
        let mut w = ((0.0, 0u64), 0usize, 0.0);
        for (k, v) in values.iter().enumerate() {
            for i in 0..6 {
                if v[i].abs() / limit[i] > w.2 {
                    w = ((v[i].abs(), k as u64 + 2), i + 1, v[i].abs() / limit[i]);
                }
            }
        }
        (w.0, w.1)
    };
    let ((speed, speed_leg), (force, force_leg)) =
        (worst(&speeds, &speed_limit), worst(&forces, &force_limit));
    assert_eq!((speed_leg, force_leg), (backwards + 1, weakest + 1), "{name}: the chosen legs are the worst");
    let listed = |v: &Vector6<f64>| v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",");
    let report = stdout_of(
        &[
            "check",
            "--model",
            model_file.to_str().unwrap(),
            "-i",
            input.to_str().unwrap(),
            "--force-limit",
            &listed(&force_limit),
            "--speed-limit",
            &listed(&speed_limit),
        ],
        String::new(),
    );
    assert!(
        upper > 0 && upper < 6 * table.len(),
        "{name}: both ends of the strokes are the nearer somewhere"
    );
    let close = |got: (f64, u64), want: (f64, u64), tolerance: f64, what: &str| {
        assert!(
            (got.0 - want.0).abs() <= tolerance * want.0.abs(),
            "{name}, {what}: {got:?} against {want:?}\n{report}"
        );
        assert_eq!(got.1, want.1, "{name}, {what}: the line\n{report}");
    };
    close(reported(&report, "worst conditioning index", "index: "), kappa, REPORTED, "conditioning");
    close(reported(&report, "nearest leg singularity", "measure "), measure, REPORTED, "leg measure");
    for (i, want) in margin.iter().enumerate() {
        close(reported(&report, &format!("leg {}:", i + 1), ": "), *want, REPORTED, "stroke margin");
    }
    // "nearest leg singularity: leg 2, measure …", "largest force: leg 4, 1234.56 N, 0.0 % of its
    // limit at line …"
    for (start, leg) in
        [("nearest leg singularity", measure_leg), ("largest force", force_leg), ("largest speed", speed_leg)]
    {
        assert!(report.contains(&format!("{start}: leg {leg},")), "{name}, {start}: leg {leg}\n{report}");
    }
    // The tour passes through some poses more than once: rows the library computes bit for bit
    // alike tie, and the differenced J_E of the test breaks the tie its own way. The line reported
    // must be one where the test's own value for that leg is the worst to the tolerance.
    let close_at = |got: (f64, u64), want: (f64, u64), values: &[Vector6<f64>], leg: usize, what: &str| {
        let tolerance = REPORTED + DIFFERENCED_JACOBIAN;
        assert!(
            (got.0 - want.0).abs() <= tolerance * want.0.abs(),
            "{name}, {what}: {got:?} against {want:?}\n{report}"
        );
        let there = values[got.1 as usize - 2][leg - 1].abs();
        assert!(
            (there - want.0).abs() <= DIFFERENCED_JACOBIAN * want.0.abs(),
            "{name}, {what}: line {} ({there}) is not the worst, line {} ({})\n{report}",
            got.1,
            want.1,
            want.0
        );
    };
    close_at(reported(&report, "largest force", ", "), force, &forces, force_leg, "force");
    close_at(reported(&report, "largest speed", ", "), speed, &speeds, speed_leg, "speed");
    // The motors, from the same forces and rates through the drive of `family-model.md`
    // ("Drives"): T = (τ/r) f with the smoothed transmission f = 1 + c̄ sgn(τ) s + ĉ s tanh(s/δ),
    // s = tanh(q̇/v_s), c̄ and ĉ the mean and half difference of 1/η − 1 and 1 − η_b, δ = 0.05;
    // I = T/k_t, U = R I + k_t ω_m, ω_m = r q̇. Each motor's peak current (value and line), its
    // RMS current by the trapezoidal rule over the rows' times, its peak voltage and speed.
    let d = model.drive().expect("the presets have drives");
    let (k_t, resistance) = (d.torque_constant.unwrap(), d.resistance.unwrap());
    let times: Vec<f64> = table.iter().map(|r| num(r, "t")).collect();
    for i in 0..6 {
        let (c_plus, c_minus) = (1.0 / d.efficiency[i] - 1.0, 1.0 - d.back_efficiency[i]);
        let motor: Vec<[f64; 3]> = forces
            .iter()
            .zip(&speeds)
            .map(|(tau, q_dot)| {
                let (tau, q_dot) = (tau[i], q_dot[i]);
                let s = (q_dot / d.velocity_scale).tanh();
                let sign = if tau >= 0.0 { 1.0 } else { -1.0 };
                let f = 1.0
                    + 0.5 * (c_plus + c_minus) * sign * s
                    + 0.5 * (c_plus - c_minus) * s * (s / 0.05).tanh();
                let current = tau / d.ratio[i] * f / k_t[i];
                let omega = d.ratio[i] * q_dot;
                [current, resistance[i] * current + k_t[i] * omega, omega]
            })
            .collect();
        let (mut sum, mut span) = (0.0, 0.0);
        for k in 1..motor.len() {
            let dt = times[k] - times[k - 1];
            sum += 0.5 * (motor[k - 1][0].powi(2) + motor[k][0].powi(2)) * dt;
            span += dt;
        }
        let rms = (sum / span).sqrt();
        let start = format!("actuator {}:", i + 1);
        let line =
            report.lines().find(|l| l.trim_start().starts_with(&start)).unwrap_or_else(|| panic!("{report}"));
        let after = |key: &str| -> f64 {
            line.split(key).nth(1).and_then(|v| v.split(' ').next()).and_then(|v| v.parse().ok()).unwrap()
        };
        let tolerance = REPORTED + DIFFERENCED_JACOBIAN;
        for (k, key) in ["peak current ", "peak voltage ", "peak speed "].iter().enumerate() {
            let want = motor.iter().map(|m| m[k].abs()).fold(0.0, f64::max);
            let got = after(key);
            assert!(
                (got - want).abs() <= tolerance * want,
                "{name}, {start} {key}{got} against {want}\n{report}"
            );
        }
        let got = after("RMS current ");
        assert!(
            (got - rms).abs() <= tolerance * rms,
            "{name}, {start} RMS current {got} against {rms}\n{report}"
        );
        // The peak current's line: one where the test's current is the largest (ties as above).
        let (_, at) = reported(&report, &start, "peak current ");
        let want = motor.iter().map(|m| m[0].abs()).fold(0.0, f64::max);
        let there = motor[at as usize - 2][0].abs();
        assert!(
            (there - want).abs() <= DIFFERENCED_JACOBIAN * want,
            "{name}, {start} the peak current's line {at}\n{report}"
        );
    }
}

/// A rating that is zero, negative or not a number, as one value or as one of six, is refused
/// naming the option and the actuator, before any row is read.
#[test]
fn a_rating_that_is_not_positive_is_refused_naming_the_actuator() {
    let pose = "x,y,z,psi,theta,phi\n0,0,0.11326598111308579,0,0,0\n".to_string();
    for (given, actuator, value) in
        [("0", 1, "0"), ("1,2,3,0,5,6", 4, "0"), ("-1", 1, "-1"), ("1,1,1,1,1,-0.5", 6, "-0.5")]
    {
        let (_, err) = failure_of(&["capability", "--force-limit", given], pose.clone());
        assert!(
            err.contains(&format!("--force-limit: actuator {actuator} = {value} must be positive")),
            "{given}: {err}"
        );
    }
    let (_, err) = failure_of(&["capability", "--speed-limit", "1,2,NaN,4,5,6"], pose);
    assert!(err.contains("--speed-limit: actuator 3 = `NaN` is not a finite number"), "{err}");
}
