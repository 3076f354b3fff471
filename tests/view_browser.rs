//! `pardyn view` in a real browser: headless Chromium (Debian's package) loads the page from a
//! `file://` address, with no network. The page must load without a console error, draw a canvas
//! that is not blank, put the platform where the model puts it (the orange plate's pixels against
//! an independent pinhole projection of the plate with the page's camera), and move with the time
//! slider through a simulation.
//!
//! These tests need Chromium, so they are ignored by a plain `cargo test`; `.ci/run` installs
//! Chromium and runs them with `cargo test --test view_browser -- --ignored`. Screenshots go to
//! `$PARDYN_SCREENSHOTS` when set (CI keeps them in `results/view/`).

use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::{Matrix3, Rotation3, Vector3};
use tempfile::TempDir;

/// The drawing size asked of the page (`#size=WxH`), pixels.
const WIDTH: usize = 640;
const HEIGHT: usize = 480;

/// The platform's colour on screen (unlit material, no antialiasing: exact but for rounding).
const PLATFORM_RGB: [u8; 3] = [255, 127, 0];
/// Per-channel slack in recognising it (SwiftShader's rounding of the colour).
const COLOUR_SLACK: i32 = 6;

/// How far the centroid of the plate's visible pixels may be from the projection of the plate's
/// image's centroid, pixels: joints and links in front of the plate hide a few of its pixels, and
/// pixels are whole (under 0.6 px seen on the presets). A plate drawn 1 mm off on the RCID is
/// about 1.3 px off, a platform radius off about 50 px.
const CENTROID_TOLERANCE_PX: f64 = 2.0;

/// The least overlap (intersection over union) of the plate's pixels with the projected outline:
/// joints and links in front of the plate hide a little of it, and edge pixels round either way
/// (0.96–0.99 seen). The plate turned the wrong way (R transposed) overlaps 0.56 on the RCID.
const MIN_OVERLAP: f64 = 0.9;

/// A canvas with fewer non-background pixels than this fraction is blank: the slenderest preset
/// (the hexaglide, 1.5 m rails about a 0.15 m platform) covers about 2 % of the drawing; an
/// empty scene covers nothing but the frame axes (well under 0.5 %).
const MIN_DRAWN_FRACTION: f64 = 0.01;

fn pardyn(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_pardyn")).args(args).output().unwrap();
    assert!(out.status.success(), "pardyn {args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

fn chromium(profile: &Path, extra: &[&str], url: &str) -> std::process::Output {
    let out = Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--window-size=1000,700",
            "--virtual-time-budget=8000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .output()
        .expect("Chromium is installed (.ci/run installs Debian's chromium)");
    assert!(out.status.success(), "chromium failed: {}", String::from_utf8_lossy(&out.stderr));
    out
}

/// The page's own report (#status) and Chromium's console lines.
fn status(dir: &Path, page: &Path, hash: &str) -> serde_json::Value {
    let out = chromium(&dir.join("profile"), &["--dump-dom"], &format!("file://{}#{hash}", page.display()));
    let dom = String::from_utf8(out.stdout).unwrap();
    let start = dom.find("<pre id=\"status\">").expect("the status element") + "<pre id=\"status\">".len();
    let end = start + dom[start..].find("</pre>").unwrap();
    let text = dom[start..end].replace("&quot;", "\"").replace("&amp;", "&");
    let status: serde_json::Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text}"));
    let stderr = String::from_utf8_lossy(&out.stderr);
    // Console errors and warnings (INFO lines are the log, and the GL driver's performance notes).
    let console: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains(":ERROR:CONSOLE") || l.contains(":WARNING:CONSOLE") || l.contains("Uncaught"))
        .collect();
    assert!(console.is_empty(), "console errors: {console:#?}");
    assert_eq!(status["errors"], serde_json::json!([]), "page errors: {status}");
    assert_eq!(status["ready"], true, "{status}");
    assert_eq!(status["canvas"], serde_json::json!([WIDTH, HEIGHT]), "{status}");
    status
}

/// Screenshot of the page: RGB rows of the whole window.
fn screenshot(dir: &Path, page: &Path, hash: &str, name: &str) -> (Vec<u8>, usize) {
    let path = match std::env::var_os("PARDYN_SCREENSHOTS") {
        Some(d) => {
            std::fs::create_dir_all(&d).unwrap();
            PathBuf::from(d).join(format!("{name}.png"))
        }
        None => dir.join(format!("{name}.png")),
    };
    chromium(
        &dir.join("profile"),
        &[&format!("--screenshot={}", path.display())],
        &format!("file://{}#{hash}", page.display()),
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let rgb: Vec<u8> = buf[..info.buffer_size()].chunks(channels).flat_map(|p| [p[0], p[1], p[2]]).collect();
    (rgb, info.width as usize)
}

fn is_platform(rgb: &[u8], width: usize, x: usize, y: usize) -> bool {
    let p = &rgb[3 * (y * width + x)..3 * (y * width + x) + 3];
    p.iter().zip(PLATFORM_RGB).all(|(&a, b)| (a as i32 - b as i32).abs() <= COLOUR_SLACK)
}

/// Within the drawing area: the fraction of pixels that are not background, and the centroid of
/// the platform-coloured ones (and their count).
fn analyse(rgb: &[u8], width: usize) -> (f64, [f64; 2], usize) {
    let (mut drawn, mut n, mut sx, mut sy) = (0usize, 0usize, 0.0, 0.0);
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let p = &rgb[3 * (y * width + x)..3 * (y * width + x) + 3];
            if p != [255, 255, 255] {
                drawn += 1;
            }
            if is_platform(rgb, width, x, y) {
                n += 1;
                sx += x as f64 + 0.5;
                sy += y as f64 + 0.5;
            }
        }
    }
    (drawn as f64 / (WIDTH * HEIGHT) as f64, [sx / n.max(1) as f64, sy / n.max(1) as f64], n)
}

/// Whether the pixel centre (x, y) is inside the polygon (even–odd rule).
fn inside(poly: &[[f64; 2]], x: f64, y: f64) -> bool {
    let mut odd = false;
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        if (a[1] > y) != (b[1] > y) && x < a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) {
            odd = !odd;
        }
    }
    odd
}

/// Intersection over union of the platform-coloured pixels and the pixels inside `poly`.
fn overlap(rgb: &[u8], width: usize, poly: &[[f64; 2]]) -> f64 {
    let (mut both, mut either) = (0usize, 0usize);
    for y in 0..HEIGHT {
        for x in 0..WIDTH {
            let (a, b) = (is_platform(rgb, width, x, y), inside(poly, x as f64 + 0.5, y as f64 + 0.5));
            both += (a && b) as usize;
            either += (a || b) as usize;
        }
    }
    both as f64 / either.max(1) as f64
}

/// The scene the page carries, read from the page itself.
fn scene_of(page: &Path) -> serde_json::Value {
    let html = std::fs::read_to_string(page).unwrap();
    let start = html.find("<script type=\"application/json\" id=\"scene-data\">").unwrap();
    let start = start + html[start..].find('>').unwrap() + 1;
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

fn v3(v: &serde_json::Value) -> Vector3<f64> {
    Vector3::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap())
}

/// Pinhole projection of `p` with the scene's camera onto the WIDTH × HEIGHT drawing: a
/// look-at camera (forward f, right s = f × up, true up u = s × f) and the vertical field of view.
fn project(scene: &serde_json::Value, p: &Vector3<f64>) -> [f64; 2] {
    let c = &scene["camera"];
    let (eye, target, up) = (v3(&c["position"]), v3(&c["target"]), v3(&c["up"]));
    let f = (target - eye).normalize();
    let s = f.cross(&up).normalize();
    let u = s.cross(&f);
    let d = p - eye;
    let tan = (c["fov_deg"].as_f64().unwrap().to_radians() / 2.0).tan();
    let aspect = WIDTH as f64 / HEIGHT as f64;
    let (nx, ny) = (d.dot(&s) / (d.dot(&f) * tan * aspect), d.dot(&u) / (d.dot(&f) * tan));
    [(nx + 1.0) / 2.0 * WIDTH as f64, (1.0 - ny) / 2.0 * HEIGHT as f64]
}

/// The plate's outline on the screen: the polygon through the platform joints in {P} (ordered by
/// angle, as the page draws it), placed at pose x and projected vertex by vertex (a projection
/// maps the plate's outline to the outline of its image).
fn plate_on_screen(scene: &serde_json::Value, x: &[f64; 6]) -> Vec<[f64; 2]> {
    let mut pts: Vec<Vector3<f64>> = scene["platform"].as_array().unwrap().iter().map(v3).collect();
    pts.sort_by(|a, b| a.y.atan2(a.x).total_cmp(&b.y.atan2(b.x)));
    // R = R_z(ψ) R_y(θ) R_x(φ) (eq. 4), written out here rather than taken from the library.
    let r: Matrix3<f64> = (Rotation3::from_axis_angle(&Vector3::z_axis(), x[3])
        * Rotation3::from_axis_angle(&Vector3::y_axis(), x[4])
        * Rotation3::from_axis_angle(&Vector3::x_axis(), x[5]))
    .into();
    let p = Vector3::new(x[0], x[1], x[2]);
    pts.iter().map(|q| project(scene, &(p + r * Vector3::new(q.x, q.y, 0.0)))).collect()
}

/// The area centroid of a polygon (shoelace).
fn area_centroid(poly: &[[f64; 2]]) -> [f64; 2] {
    let (mut area, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for k in 0..poly.len() {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        let cross = a[0] * b[1] - b[0] * a[1];
        area += cross / 2.0;
        cx += (a[0] + b[0]) * cross / 6.0;
        cy += (a[1] + b[1]) * cross / 6.0;
    }
    [cx / area, cy / area]
}

fn home(scene: &serde_json::Value) -> [f64; 6] {
    let x = &scene["frames"][0]["x"];
    std::array::from_fn(|i| x[i].as_f64().unwrap())
}

/// Checks the plate's pixels against the model's pose; returns the projected plate centre.
fn check_platform_position(dir: &Path, page: &Path, name: &str, x: &[f64; 6]) -> [f64; 2] {
    let scene = scene_of(page);
    status(dir, page, &format!("size={WIDTH}x{HEIGHT}"));
    let (rgb, width) = screenshot(dir, page, &format!("size={WIDTH}x{HEIGHT}"), name);
    let (drawn, centroid, n) = analyse(&rgb, width);
    assert!(drawn > MIN_DRAWN_FRACTION, "{name}: the canvas is blank ({:.1} % drawn)", drawn * 100.0);
    assert!(n > 200, "{name}: only {n} platform pixels");
    let outline = plate_on_screen(&scene, x);
    let expected = area_centroid(&outline);
    let iou = overlap(&rgb, width, &outline);
    assert!(iou > MIN_OVERLAP, "{name}: the plate's pixels overlap its projected outline by only {iou:.3}");
    let miss = ((centroid[0] - expected[0]).powi(2) + (centroid[1] - expected[1]).powi(2)).sqrt();
    eprintln!("{name}: {n} platform pixels centred {miss:.2} px from the projection, overlap {iou:.3}");
    assert!(
        miss < CENTROID_TOLERANCE_PX,
        "{name}: the platform's pixels centre on {centroid:?}, the model puts it at {expected:?} ({miss:.1} px)"
    );
    expected
}

#[test]
#[ignore = "needs Chromium: .ci/run installs it and runs these with --ignored"]
fn every_preset_draws_its_platform_where_the_model_puts_it() {
    let dir = TempDir::new().unwrap();
    for preset in ["rcid", "hexaglide", "gough-stewart", "servo-hexapod"] {
        let page = dir.path().join(format!("{preset}.html"));
        let model = format!("preset:{preset}");
        pardyn(&["view", "--model", &model, "--output", page.to_str().unwrap()]);
        let x0 = home(&scene_of(&page));
        let at_home = check_platform_position(dir.path(), &page, &format!("view-{preset}-home"), &x0);
        // Moved and turned within the task workspace: the plate follows.
        let [radius, angle] = pardyn::task_space::task_workspace(&pardyn::Model::preset(preset).unwrap());
        let mut x = x0;
        x[0] += 0.9 * radius;
        x[1] -= 0.4 * radius;
        x[3] += 0.8 * angle;
        x[5] += 0.3 * angle;
        let pose: Vec<String> = x.iter().map(|v| v.to_string()).collect();
        let moved = dir.path().join(format!("{preset}-moved.html"));
        pardyn(&["view", "--model", &model, "--pose", &pose.join(","), "--output", moved.to_str().unwrap()]);
        let there = check_platform_position(dir.path(), &moved, &format!("view-{preset}-moved"), &x);
        // The check can tell the two poses apart.
        let shift = ((there[0] - at_home[0]).powi(2) + (there[1] - at_home[1]).powi(2)).sqrt();
        assert!(shift > 2.0 * CENTROID_TOLERANCE_PX, "{preset}: the plate moves only {shift:.1} px");
    }
}

#[test]
#[ignore = "needs Chromium: .ci/run installs it and runs these with --ignored"]
fn the_slider_plays_a_simulation() {
    let dir = TempDir::new().unwrap();
    let sim = dir.path().join("sim");
    pardyn(&["simulate", "-q", "--builtin", "oscillation", "--output-dir", sim.to_str().unwrap()]);
    let records = sim.join("simulation.csv");
    let page = dir.path().join("sim.html");
    pardyn(&["view", "--simulation", records.to_str().unwrap(), "--output", page.to_str().unwrap()]);
    let text = std::fs::read_to_string(&records).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    let mut seen = vec![];
    for t in [0.5, 1.5, 3.2] {
        let s = status(dir.path(), &page, &format!("t={t}&size={WIDTH}x{HEIGHT}"));
        let shown = s["t"].as_f64().unwrap();
        // The page carries every third record of 4 001 (2 000 frames at most): within 3 ms.
        assert!((shown - t).abs() <= 0.003 + 1e-9, "asked t = {t}, shown {shown}");
        let row = rows.iter().find(|r| (r[col("t")].parse::<f64>().unwrap() - shown).abs() < 1e-9).unwrap();
        for (k, c) in ["x", "y", "z", "psi", "theta", "phi"].iter().enumerate() {
            let want: f64 = row[col(c)].parse().unwrap();
            assert_eq!(s["x"][k].as_f64().unwrap(), want, "{c} at t = {shown}");
        }
        let (rgb, width) =
            screenshot(dir.path(), &page, &format!("t={t}&size={WIDTH}x{HEIGHT}"), &format!("sim-{t}"));
        seen.push(analyse(&rgb, width).1);
    }
    assert!(seen.windows(2).all(|w| w[0] != w[1]), "the platform moves with the slider: {seen:?}");
}

#[test]
#[ignore = "needs Chromium: .ci/run installs it and runs these with --ignored"]
fn a_workspace_map_shows_as_a_point_cloud() {
    let dir = TempDir::new().unwrap();
    let map = dir.path().join("map.csv");
    let mut text = String::from("x,y,z,limit,condition\n");
    for k in 0..400 {
        let (a, b) = (k as f64 * 0.1, k as f64 * 0.37);
        let limit = if k % 3 == 0 { "stroke" } else { "reach" };
        text += &format!(
            "{},{},{},{limit},{}\n",
            0.02 * a.cos(),
            0.02 * b.sin(),
            0.1132 + 0.01 * (a * 0.3).sin(),
            1.0 + k as f64
        );
    }
    std::fs::write(&map, text).unwrap();
    for extra in [&[][..], &["--color-by", "condition"][..]] {
        let page = dir.path().join("map.html");
        let mut args = vec!["view", "--workspace", map.to_str().unwrap(), "--output", page.to_str().unwrap()];
        args.extend(extra);
        pardyn(&args);
        let scene = scene_of(&page);
        assert_eq!(scene["workspace"]["points"].as_array().unwrap().len(), 400);
        status(dir.path(), &page, &format!("size={WIDTH}x{HEIGHT}"));
        let (rgb, width) = screenshot(dir.path(), &page, &format!("size={WIDTH}x{HEIGHT}"), "workspace");
        assert!(analyse(&rgb, width).0 > MIN_DRAWN_FRACTION);
    }
}
