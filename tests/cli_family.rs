//! Every subcommand on every preset and on an edited `[[legs]]` file of each type, through the
//! real binary: the pose → actuator → pose chain, inverse → forward dynamics, the breakdown columns
//! of the type, trajectories, simulation, export, counts.

use super::common;

use std::collections::HashMap;

use assert_cmd::Command;
use common::rel_diff;
use nalgebra::Vector6;
use tempfile::TempDir;

/// Forward kinematics through text files, relative to the model's size: Newton to 1e-12 of it.
const FK_RELATIVE: f64 = 1e-9;
/// Forward∘inverse dynamics through text files: two 6×6 solves.
const ROUND_TRIP_RELATIVE: f64 = 1e-9;

fn pardyn() -> Command {
    Command::cargo_bin("pardyn").expect("the binary is built")
}

fn rows(text: &str) -> Vec<HashMap<String, f64>> {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
    r.records()
        .map(|rec| header.iter().cloned().zip(rec.unwrap().iter().map(|v| v.parse().unwrap())).collect())
        .collect()
}

fn run(args: &[&str], stdin: &str) -> String {
    let out =
        pardyn().args(args).write_stdin(stdin.to_string()).assert().success().get_output().stdout.clone();
    String::from_utf8(out).unwrap()
}

fn six(row: &HashMap<String, f64>, prefix: &[&str]) -> Vector6<f64> {
    Vector6::from_fn(|k, _| row[prefix[k]])
}

const POSE: [&str; 6] = ["x", "y", "z", "psi", "theta", "phi"];

/// The model arguments of every case: the presets, and each preset's printed file with its first
/// leg's base moved by 2 mm (a measured, non-symmetric `[[legs]]` file of each type).
fn cases(dir: &TempDir) -> Vec<(String, String)> {
    let mut out = vec![];
    for name in ["rcid", "hexaglide", "gough-stewart", "servo-hexapod"] {
        out.push((name.to_string(), format!("preset:{name}")));
        let text = run(&["model", "--preset", name], "");
        // Move leg 1's base: edit its first coordinate.
        let start = text.find("base = [").unwrap() + "base = [".len();
        let end = start + text[start..].find(',').unwrap();
        let moved: f64 = text[start..end].trim().parse::<f64>().unwrap() + 0.002;
        let edited = format!("{}{moved}{}", &text[..start], &text[end..]);
        let path = dir.path().join(format!("{name}-edited.toml"));
        std::fs::write(&path, edited).unwrap();
        out.push((format!("{name} (edited)"), path.to_str().unwrap().to_string()));
    }
    out
}

#[test]
fn every_subcommand_works_on_every_type() {
    let dir = TempDir::new().unwrap();
    for (name, model) in cases(&dir) {
        let m = ["--model", model.as_str()];
        // The printed model reads back.
        let printed = run(&["model", m[0], m[1]], "");
        assert!(pardyn::Model::from_toml(&printed).is_ok(), "{name}: the printed model reads back");
        // A trajectory of the task workspace (every 10th sample), its inverse kinematics and back.
        let traj = run(&["trajectory", "--builtin", "tour", "--rate", "10", m[0], m[1]], "");
        let tour = rows(&traj);
        assert!(tour.len() > 50, "{name}: {} samples", tour.len());
        let ik = rows(&run(&["inverse-kinematics", m[0], m[1]], &traj));
        let ls: String = {
            let mut s = String::from("l1,l2,l3,l4,l5,l6\n");
            for r in &ik {
                let v: Vec<String> = (1..=6).map(|i| r[&format!("l{i}")].to_string()).collect();
                s += &(v.join(",") + "\n");
            }
            s
        };
        let fk = rows(&run(&["forward-kinematics", m[0], m[1]], &ls));
        let model_obj = if let Some(p) = model.strip_prefix("preset:") {
            pardyn::Model::preset(p).unwrap()
        } else {
            pardyn::Model::from_toml(&std::fs::read_to_string(&model).unwrap()).unwrap()
        };
        let ell = model_obj.mechanism().characteristic_length;
        for (a, b) in tour.iter().zip(&fk) {
            let mut d = six(a, &POSE) - six(b, &POSE);
            for k in 0..3 {
                d[k] /= ell;
            }
            assert!(d.amax() < FK_RELATIVE, "{name}: FK(IK(x)) off by {d}");
        }
        // Inverse dynamics with the breakdown: the type's groups, adding up to tau.
        let id_text = run(&["inverse-dynamics", "--breakdown", m[0], m[1]], &traj);
        let id = rows(&id_text);
        let header = id_text.lines().next().unwrap();
        let groups = model_obj.mechanism().groups();
        for g in groups {
            assert!(header.contains(&format!("tau_{g}1")), "{name}: tau_{g} in {header}");
        }
        // Every share the header has (the drives' rotors where the preset has them).
        let shares: Vec<&str> =
            header.split(',').filter_map(|c| c.strip_prefix("tau_")?.strip_suffix('1')).collect();
        for g in ["platform", "gravity", "wrench"] {
            assert!(shares.contains(&g), "{name}: tau_{g} in {header}");
        }
        for r in &id {
            for i in 1..=6 {
                let parts: f64 = shares.iter().map(|g| r[&format!("tau_{g}{i}")]).sum();
                let tau = r[&format!("tau{i}")];
                assert!((parts - tau).abs() <= 1e-9 * (1.0 + tau.abs()), "{name}: breakdown of tau{i}");
            }
        }
        // Forward dynamics gives the accelerations back.
        let fd = rows(&run(&["forward-dynamics", m[0], m[1]], &id_text));
        for (a, b) in id.iter().zip(&fd) {
            let acc = |r: &HashMap<String, f64>| Vector6::from_fn(|k, _| r[&format!("dd{}", POSE[k])]);
            let d = rel_diff(acc(b).as_slice(), acc(a).as_slice(), 1.0);
            assert!(d < ROUND_TRIP_RELATIVE, "{name}: FD(ID) off by {d:e}");
        }
        // Simulation, export, counts.
        let out = dir.path().join(format!("sim-{}", name.replace([' ', '(', ')'], "")));
        run(
            &[
                "simulate",
                m[0],
                m[1],
                "--quiet",
                "--builtin",
                "oscillation",
                "--duration",
                "0.3",
                "--output-dir",
                out.to_str().unwrap(),
            ],
            "",
        );
        let summary = std::fs::read_to_string(out.join("summary.txt")).unwrap();
        assert!(!summary.contains("STOPPED"), "{name}: {summary}");
        let xml = run(&["export-mjcf", m[0], m[1]], "");
        assert_eq!(xml.matches("<connect ").count(), 6, "{name}");
        assert_eq!(xml.matches("<motor ").count(), 6, "{name}");
        assert!(xml.contains(model_obj.kind().name()), "{name}");
    }
}

#[test]
fn ops_counts_every_type() {
    let text = run(&["ops", "--model", "preset:gough-stewart"], "");
    assert!(text.contains("this model (6-UPS)") && text.contains("servo-hexapod (6-RUS)"), "{text}");
    assert!(text.contains("Table 2 is for the RCID"), "{text}");
    // No empty column, no empty cell: a count that does not exist is "-", and a table of the
    // fast path alone has no Lagrange columns.
    for line in text.lines().filter(|l| l.starts_with('|') && !l.starts_with("|-")) {
        let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
        assert!(cells[1..].iter().all(|c| !c.is_empty()), "an empty cell: {line}");
    }
    let family = &text[text.find("The fast path on each leg type").expect("the family's tables")..];
    assert!(!family.contains("Lagrange"), "{family}");
}

/// The family's rows count what their labels say: the pose stage is part of inverse dynamics,
/// which the breakdown extends (every group's share on top of the same loads) and forward
/// dynamics extends too (the inertia and its solve), on every type.
#[test]
fn the_fast_path_rows_count_what_they_name() {
    for name in ["rcid", "hexaglide", "gough-stewart", "servo-hexapod"] {
        let rows = pardyn::effort::fast_path_rows(&pardyn::Model::preset(name).unwrap()).unwrap();
        let total = |label: &str| {
            let r =
                rows.iter().find(|r| r.label.starts_with(label)).unwrap_or_else(|| panic!("{name}: {label}"));
            let c = r.momentum.nontrivial;
            c.add + c.mul + c.div
        };
        let (pose, id, breakdown, fd) = (
            total("pose kinematics"),
            total("inverse dynamics, fast path"),
            total("inverse dynamics with the breakdown"),
            total("forward dynamics, fast path"),
        );
        assert!(pose < id && id < breakdown && id < fd, "{name}: {pose} {id} {breakdown} {fd}");
    }
}

#[test]
fn an_unknown_preset_lists_the_presets() {
    let out = pardyn().args(["model", "--preset", "tripod"]).assert().failure().get_output().stderr.clone();
    let err = String::from_utf8(out).unwrap();
    assert!(err.contains("tripod") && err.contains("gough-stewart"), "{err}");
}

#[test]
fn unreachable_and_out_of_stroke_rows_fail_naming_the_leg() {
    // The servo hexapod's platform 0.2 m above home: no crank reaches (leg 1 is the first).
    let out = pardyn()
        .args(["inverse-kinematics", "--model", "preset:servo-hexapod"])
        .write_stdin("x,y,z,psi,theta,phi\n0,0,0.33,0,0,0\n")
        .assert()
        .failure()
        .get_output()
        .stderr
        .clone();
    let err = String::from_utf8(out).unwrap();
    assert!(err.contains("line 2") && err.contains("leg 1") && err.contains("unreachable"), "{err}");
    // The Gough–Stewart platform 1 m above home: every leg beyond its stroke, leg 1 named.
    let out = pardyn()
        .args(["inverse-dynamics", "--model", "preset:gough-stewart"])
        .write_stdin(
            "x,y,z,psi,theta,phi,dx,dy,dz,dpsi,dtheta,dphi,ddx,ddy,ddz,ddpsi,ddtheta,ddphi\n0,0,2.6,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n",
        )
        .assert()
        .failure()
        .get_output()
        .stderr
        .clone();
    let err = String::from_utf8(out).unwrap();
    assert!(err.contains("leg 1") && err.contains("stroke") && !err.contains("NaN"), "{err}");
}

#[test]
fn the_paper_matrix_form_refuses_other_types_by_name() {
    let model = pardyn::Model::preset("gough-stewart").unwrap();
    match pardyn::dynamics::paper::PaperModel::new(&model) {
        Err(pardyn::Error::Unsupported { kind: "6-UPS", supported: "6-PUS", .. }) => {}
        other => panic!("{other:?}"),
    }
}
