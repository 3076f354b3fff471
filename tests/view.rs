//! `pardyn view` without a browser: the page is self-contained, carries the model's scene (checked
//! against the kinematics written out here), thins long simulations, and refuses bad input
//! plainly. The browser tests are in tests/view_browser.rs.

use assert_cmd::Command;
use nalgebra::Vector3;
use tempfile::TempDir;

/// The scene's points are the library's kinematics written as JSON (shortest round-trip floats,
/// read back by serde_json's exact parser) and the closure below uses the same f64 arithmetic
/// in another order: equal to rounding.
const GEOMETRY_TOLERANCE: f64 = 1e-12;

fn pardyn() -> Command {
    Command::cargo_bin("pardyn").expect("the binary is built")
}

fn page_of(args: &[&str]) -> String {
    let out = pardyn().arg("view").args(args).assert().success().get_output().stdout.clone();
    String::from_utf8(out).unwrap()
}

fn scene(html: &str) -> serde_json::Value {
    let start = html.find("id=\"scene-data\">").unwrap() + "id=\"scene-data\">".len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

fn v3(v: &serde_json::Value) -> Vector3<f64> {
    Vector3::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap())
}

#[test]
fn the_page_is_self_contained() {
    let html = page_of(&[]);
    // three.js inlined, with its license header, and nothing fetched from anywhere.
    assert!(html.contains("Copyright 2010-2024 Three.js Authors"));
    assert!(html.contains("class OrbitControls"));
    for fetch in ["src=\"http", "href=\"http", "src='http", "import('http", "from 'http", "from \"http"] {
        assert!(!html.contains(fetch), "the page fetches: {fetch}");
    }
    assert_eq!(html.matches("<script").count(), 4, "scene, three.js, controls, the page's module");
}

#[test]
fn every_leg_of_every_preset_closes_in_the_scene() {
    // At home, and turned about all three axes (at home ᴮR_P is the identity, and a rotation
    // written by columns for rows would close there too).
    let scenes = ["rcid", "hexaglide", "gough-stewart", "servo-hexapod"].into_iter().flat_map(|preset| {
        let model = format!("preset:{preset}");
        let home = scene(&page_of(&["--model", &model]));
        let x: Vec<f64> =
            home["frames"][0]["x"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let turned = [x[0] + 1e-3, x[1] - 2e-3, x[2], x[3] + 0.06, x[4] - 0.05, x[5] + 0.04];
        let pose = turned.map(|v| format!("{v:?}")).join(",");
        let turned = scene(&page_of(&["--model", &model, "--pose", &pose]));
        [(preset, home), (preset, turned)]
    });
    for (preset, s) in scenes {
        let frame = &s["frames"][0];
        let x: Vec<f64> = frame["x"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let r = frame["r"].as_array().unwrap();
        let rot = nalgebra::Matrix3::from_fn(|i, j| r[3 * i + j].as_f64().unwrap());
        assert!((rot * rot.transpose() - nalgebra::Matrix3::identity()).amax() < GEOMETRY_TOLERANCE);
        for i in 0..6 {
            // The platform joint s_i = P + R p_i.
            let s_i = Vector3::new(x[0], x[1], x[2]) + rot * v3(&s["platform"][i]);
            assert!((s_i - v3(&frame["s"][i])).amax() < GEOMETRY_TOLERANCE, "{preset} leg {}", i + 1);
            let u = v3(&frame["u"][i]);
            let q = frame["q"][i].as_f64().unwrap();
            let g = &s["guides"][i];
            match g["type"].as_str().unwrap() {
                // The slider sits on its rail at q along it from the base point.
                "rail" => {
                    let (a, b) = (v3(&g["start"]), v3(&g["end"]));
                    let axis = (b - a).normalize();
                    let on = v3(&s["base"][i]) + axis * q;
                    assert!(
                        (on - u).amax() < GEOMETRY_TOLERANCE,
                        "{preset} leg {}: slider off its rail",
                        i + 1
                    );
                }
                // The leg runs from its universal joint to the platform joint, q long.
                "cylinder" => {
                    assert!((u - v3(&g["base"])).amax() < GEOMETRY_TOLERANCE);
                    assert!(((s_i - u).norm() - q).abs() < GEOMETRY_TOLERANCE, "{preset} leg {}", i + 1);
                }
                // The crank end is h from the centre, square to the motor axis.
                "motor" => {
                    let c = v3(&g["centre"]);
                    let h = g["crank_length"].as_f64().unwrap();
                    assert!(((u - c).norm() - h).abs() < GEOMETRY_TOLERANCE, "{preset} leg {}", i + 1);
                    assert!((u - c).dot(&v3(&g["axis"])).abs() < GEOMETRY_TOLERANCE);
                }
                other => panic!("unknown guide {other}"),
            }
        }
    }
}

#[test]
fn a_long_simulation_is_thinned_keeping_its_ends() {
    let dir = TempDir::new().unwrap();
    let sim = dir.path().join("sim");
    pardyn()
        .args(["simulate", "-q", "--builtin", "oscillation", "--duration", "6.002", "--output-dir"])
        .arg(&sim)
        .assert()
        .success();
    let records = sim.join("simulation.csv");
    let s = scene(&page_of(&["--simulation", records.to_str().unwrap()]));
    let frames = s["frames"].as_array().unwrap();
    // 6 003 records, every fourth kept (the 1 501 up to 6 s) and the last, which is not a
    // fourth: 1 502 frames.
    assert_eq!(frames.len(), 1502);
    assert_eq!(frames[0]["t"].as_f64().unwrap(), 0.0);
    let last_record = std::fs::read_to_string(&records)
        .unwrap()
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse::<f64>()
        .unwrap();
    assert!((last_record - 6.002).abs() < 1e-12, "{last_record}");
    assert_eq!(frames.last().unwrap()["t"].as_f64().unwrap(), last_record);
    assert_eq!(frames[frames.len() - 2]["t"].as_f64().unwrap(), 6.0);
    assert!(frames.iter().all(|f| f["tau"].is_array()), "the forces come along");
}

#[test]
fn bad_input_is_refused_plainly() {
    let fail = |args: &[&str]| -> String {
        let out = pardyn().arg("view").args(args).assert().failure().get_output().clone();
        String::from_utf8(out.stderr).unwrap()
    };
    assert!(fail(&["--pose", "0,0,0.11"]).contains("six values"));
    assert!(fail(&["--pose", "0,0,zz,0,0,0"]).contains("z = `zz`"));
    let msg = fail(&["--pose", "0,0,0.3,0,0,0"]);
    assert!(msg.contains("leg 1") && msg.contains("stroke"), "{msg}");
    let dir = TempDir::new().unwrap();
    let bad = dir.path().join("sim.csv");
    std::fs::write(&bad, "t,x,y,z,psi,theta,phi\n0,0,0,0.11,0,0,0\n0.1,0,0,oops,0,0,0\n").unwrap();
    let msg = fail(&["--simulation", bad.to_str().unwrap()]);
    assert!(msg.contains("sim.csv") && msg.contains("line 3, column `z`"), "{msg}");
    let map = dir.path().join("map.csv");
    std::fs::write(&map, "x,y\n0,0\n").unwrap();
    assert!(fail(&["--workspace", map.to_str().unwrap()]).contains("`z`"));
}

#[test]
fn a_workspace_map_is_coloured_by_the_column_asked_for() {
    let dir = TempDir::new().unwrap();
    let map = dir.path().join("map.csv");
    // The third cell is outside (no conditioning): it is left out when colouring by it.
    std::fs::write(
        &map,
        "x,y,z,limit,condition\n0.01,0,0.11,,2.5\n0,0.01,0.11,,7.25\n0.05,0,0.11,stroke leg 2,\n",
    )
    .unwrap();
    let path = map.to_str().unwrap();
    let by_condition = scene(&page_of(&["--workspace", path, "--color-by", "condition"]));
    let w = &by_condition["workspace"];
    assert_eq!(w["value_name"], "condition");
    assert_eq!(w["values"], serde_json::json!([2.5, 7.25]));
    assert_eq!(w["points"], serde_json::json!([[0.01, 0.0, 0.11], [0.0, 0.01, 0.11]]));
    // By default the limiting constraint labels every cell.
    let by_limit = scene(&page_of(&["--workspace", path]));
    assert_eq!(by_limit["workspace"]["labels"], serde_json::json!(["", "", "stroke leg 2"]));
    assert_eq!(by_limit["workspace"]["points"].as_array().unwrap().len(), 3);
}
