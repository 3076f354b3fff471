//! Shared fixtures of the integration tests: the two models, seeded random states over the
//! workspace, and small helpers. Tolerances live in each test file, next to their reasons.
#![allow(dead_code)]

use nalgebra::{Matrix3, Rotation3, Unit, Vector3, Vector6};
use pardyn::kinematics::euler_angles;
use pardyn::model::{EnvironmentSpec, LegSpin, ModelSpec, RusLowerJoint};
use pardyn::{ActuatorForces, Model, lagrange};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// The built-in RCID.
pub fn rcid() -> Model {
    Model::rcid()
}

/// A deliberately different manipulator of the family: φ_P ≠ 0, b_cm ≠ L/2, other lengths,
/// masses and inertias, and gravity tilted off z_B, so that no test depends on the defaults.
pub const OTHER_MODEL: &str = include_str!("../data/other_model.toml");

/// The second model's description.
pub fn other_spec() -> ModelSpec {
    ModelSpec::from_toml(OTHER_MODEL).expect("the second test model parses")
}

/// The second model, validated.
pub fn other() -> Model {
    Model::from_spec(&other_spec()).expect("the second test model is valid")
}

/// A preset made deliberately non-symmetric: every base and platform point moved by a few
/// millimetres (scaled to the model's size), 6-PUS rails and 6-RUS axes tilted, the platform's
/// centre of mass offset with products of inertia, gravity tilted off z_B.
pub fn skewed(preset: &str) -> Model {
    let base = Model::preset(preset).expect("presets are valid");
    let mut spec = base.spec().clone();
    let scale = base.mechanism().characteristic_length;
    let legs = spec.legs.as_mut().expect("presets list their legs");
    for (i, leg) in legs.iter_mut().enumerate() {
        let k = i as f64 + 1.0;
        let jitter = |v: [f64; 3], a: f64| {
            [
                v[0] + a * scale * (0.7 * k).sin(),
                v[1] + a * scale * (1.3 * k).cos(),
                v[2] + a * scale * 0.3 * (2.1 * k).sin(),
            ]
        };
        leg.base = leg.base.map(|b| jitter(b, 0.03));
        leg.platform = leg.platform.map(|p| jitter(p, 0.02));
        leg.rail =
            leg.rail.map(|r| [r[0] + 0.08 * (1.7 * k).sin(), r[1] + 0.08 * (0.9 * k).cos(), r[2] + 0.05]);
        leg.axis =
            leg.axis.map(|a| [a[0] + 0.06 * (1.1 * k).sin(), a[1] + 0.06 * (0.5 * k).cos(), a[2] + 0.04]);
        leg.link_length = leg.link_length.map(|l| l * (1.0 + 0.01 * (0.8 * k).sin()));
    }
    let p = spec.platform.as_mut().expect("presets have a platform");
    let i = p.inertia.clone().expect("presets give the platform inertia");
    let (ixx, iyy, izz) = (i[0], i[1], i[2]);
    p.inertia = Some(vec![ixx, iyy * 1.1, izz, 0.03 * ixx, -0.02 * iyy, 0.015 * izz]);
    p.com = Some([0.11 * scale, -0.07 * scale, 0.05 * scale]);
    let g = 9.81;
    spec.environment = Some(EnvironmentSpec { gravity: Some([0.12 * g, -0.08 * g, -0.99 * g]) });
    Model::from_spec(&spec).unwrap_or_else(|e| panic!("the skewed {preset} is valid: {e}"))
}

/// The second model with its platform's centre of mass 4–5 mm off P (in {P}): the case where
/// the paper form's V_E carries the moment about a moving point and d/dt I_P|B its m [ρ̇]× blocks.
pub fn other_with_offset_com() -> Model {
    let mut spec = other_spec();
    spec.platform.get_or_insert_with(Default::default).com = Some([0.004, -0.003, 0.002]);
    Model::from_spec(&spec).expect("a valid offset")
}

/// Every type of the family, deliberately non-symmetric.
pub fn family() -> Vec<(&'static str, Model)> {
    vec![
        ("skewed hexaglide (6-PUS)", skewed("hexaglide")),
        ("skewed gough-stewart (6-UPS)", skewed("gough-stewart")),
        ("skewed servo-hexapod (6-RUS)", skewed("servo-hexapod")),
    ]
}

/// A state of a model's workspace: the paper's workspace shape scaled to the model (position
/// ball `r`, angle up to `angle`), velocities and accelerations scaled to its size.
pub fn scaled_state(
    model: &Model,
    r: f64,
    angle: f64,
) -> impl Strategy<Value = (Vector6<f64>, Vector6<f64>, Vector6<f64>)> {
    let home = model.home_pose();
    let ell = model.mechanism().characteristic_length;
    (
        prop::array::uniform3(-1.0f64..1.0),
        prop::array::uniform3(-1.0f64..1.0),
        prop::array::uniform3(-1.0f64..1.0),
        prop::array::uniform3(-1.0f64..1.0),
        prop::array::uniform3(-1.0f64..1.0),
        prop::array::uniform3(-1.0f64..1.0),
    )
        .prop_map(move |(d, e, v, w, a, b)| {
            let x = Vector6::new(
                home[0] + r * d[0] / 1.8,
                home[1] + r * d[1] / 1.8,
                home[2] + r * d[2] / 1.8,
                home[3] + angle * e[0] / 1.8,
                home[4] + angle * e[1] / 1.8,
                home[5] + angle * e[2] / 1.8,
            );
            let xd = Vector6::new(
                2.0 * ell * v[0],
                2.0 * ell * v[1],
                2.0 * ell * v[2],
                3.0 * w[0],
                3.0 * w[1],
                3.0 * w[2],
            );
            let xdd = Vector6::new(
                20.0 * ell * a[0],
                20.0 * ell * a[1],
                20.0 * ell * a[2],
                30.0 * b[0],
                30.0 * b[1],
                30.0 * b[2],
            );
            (x, xd, xdd)
        })
}

/// Both models, named for messages.
pub fn models() -> Vec<(&'static str, Model)> {
    vec![("rcid", rcid()), ("other", other())]
}

/// Proptest configuration: a fixed seed, so every run checks the same states.
pub fn seeded(cases: u32) -> Config {
    Config { cases, rng_seed: RngSeed::Fixed(0x5eed_2008), failure_persistence: None, ..Config::default() }
}

/// A pose of the paper's workspace around `home`: the platform centre in a ball of radius 10 mm,
/// rotated by up to 15° about any axis through it.
pub fn pose_in_workspace(home: Vector6<f64>) -> impl Strategy<Value = Vector6<f64>> {
    (
        prop::array::uniform3(-1.0f64..1.0),
        0.0f64..1.0,
        prop::array::uniform3(-1.0f64..1.0),
        0.0f64..=15f64.to_radians(),
    )
        .prop_filter("direction vectors must be non-degenerate", |(d, _, a, _)| {
            let (d, a) = (Vector3::from(*d), Vector3::from(*a));
            d.norm() > 1e-3 && d.norm() <= 1.0 && a.norm() > 1e-3
        })
        .prop_map(move |(d, u, axis, angle)| {
            let d = Vector3::from(d);
            let offset = d.normalize() * 0.010 * u.cbrt();
            let r: Matrix3<f64> =
                Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::from(axis)), angle).into_inner();
            let e = euler_angles(&r);
            Vector6::new(home[0] + offset.x, home[1] + offset.y, home[2] + offset.z, e.x, e.y, e.z)
        })
}

/// A platform velocity: up to 0.22 m/s per axis (the RCID's vertical maximum) and 4 rad/s per
/// Euler rate.
pub fn velocity() -> impl Strategy<Value = Vector6<f64>> {
    (prop::array::uniform3(-0.22f64..0.22), prop::array::uniform3(-4.0f64..4.0))
        .prop_map(|(v, w)| Vector6::new(v[0], v[1], v[2], w[0], w[1], w[2]))
}

/// A platform acceleration: up to 5 m/s² and 60 rad/s² per component.
pub fn acceleration() -> impl Strategy<Value = Vector6<f64>> {
    (prop::array::uniform3(-5.0f64..5.0), prop::array::uniform3(-60.0f64..60.0))
        .prop_map(|(v, w)| Vector6::new(v[0], v[1], v[2], w[0], w[1], w[2]))
}

/// A full state (x, ẋ, ẍ) in the workspace of `home`.
pub fn state(home: Vector6<f64>) -> impl Strategy<Value = (Vector6<f64>, Vector6<f64>, Vector6<f64>)> {
    (pose_in_workspace(home), velocity(), acceleration())
}

/// max |a − b| / max(|b|∞, floor): a relative difference that does not blow up on zero entries.
pub fn rel_diff(a: &[f64], b: &[f64], floor: f64) -> f64 {
    let scale = b.iter().fold(floor, |m, v| m.max(v.abs()));
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// A state drawn on `reference` (by [`scaled_state`]) mapped onto `model`: its offset from the
/// reference's home at 5 % about the model's home, lengths in the model's characteristic length.
pub fn mapped(
    reference: &Model,
    model: &Model,
    (x, xd, xdd): (Vector6<f64>, Vector6<f64>, Vector6<f64>),
) -> [Vector6<f64>; 3] {
    let (h0, h) = (reference.home_pose(), model.home_pose());
    let ell = model.mechanism().characteristic_length / reference.mechanism().characteristic_length;
    let unit = |v: Vector6<f64>| Vector6::new(v[0] * ell, v[1] * ell, v[2] * ell, v[3], v[4], v[5]);
    [h + unit(x - h0) * 0.05, unit(xd), unit(xdd)]
}

/// Each inertial share of the breakdown `f` of `model` at (x, ẋ, ẍ) (the platform, every leg body
/// group, the rotors) against Lagrange's equations of that part's kinetic energy alone
/// ([`lagrange::inertial_force_of`]) mapped to the actuators: the share's name and its largest
/// difference relative to the largest |τ_i|.
pub fn share_differences(
    model: &Model,
    x: &Vector6<f64>,
    xd: &Vector6<f64>,
    xdd: &Vector6<f64>,
    f: &ActuatorForces<f64>,
) -> Vec<(&'static str, f64)> {
    let pk = pardyn::PoseKinematics::new(model, x).unwrap();
    let scale = f.tau.abs().max();
    let mut parts = vec![
        ("platform", lagrange::Part::Platform, f.platform),
        ("rotors", lagrange::Part::Rotors, f.rotors),
    ];
    for (k, group) in model.mechanism().groups().iter().enumerate() {
        parts.push((group, lagrange::Part::Group(k), f.legs[k]));
    }
    parts
        .into_iter()
        .map(|(share, part, value)| {
            let lag = pk.actuator_forces(&lagrange::inertial_force_of(model, x, xd, xdd, part).unwrap());
            (share, rel_diff(value.as_slice(), lag.as_slice(), scale))
        })
        .collect()
}

/// One process pair at a time in a test binary that runs real-time processes: the tests of a
/// binary run in parallel threads on a machine of two cores, and each process's timing is part of
/// what the tests check. Each test holds the guard while it runs.
pub fn serial() -> std::sync::MutexGuard<'static, ()> {
    static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

/// A free UDP port on loopback (bound and released: the process under test binds it next).
pub fn free_port() -> std::net::SocketAddr {
    std::net::UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap()
}

/// A skewed preset with thick leg bodies (axial moments near their triangle-inequality bound
/// I_xx ≤ 2 I⊥: a 6-UPS cylinder of 50 mm radius and more) and, for the 6-RUS, universal joints at
/// the crank ends, so that every type's links spin.
pub fn thick(preset: &str) -> Model {
    let mut spec = skewed(preset).spec().clone();
    for l in spec.link.iter_mut() {
        let i = l.inertia.unwrap();
        l.inertia = Some([1.2 * i[1], i[1], i[2]]);
    }
    for b in [spec.cylinder.as_mut(), spec.piston.as_mut()].into_iter().flatten() {
        let i = b.inertia.unwrap();
        b.inertia = Some([0.8 * i[1], i[1], i[2]]);
    }
    if preset == "servo-hexapod" {
        spec.mechanism.as_mut().unwrap().rus_lower_joint = Some(RusLowerJoint::Universal);
    }
    Model::from_spec(&spec).unwrap()
}

/// The thick models, and one with every universal joint's first axis turned 35° about its leg
/// from the default (`u_axis`).
pub fn spinning() -> Vec<(&'static str, Model)> {
    let mut turned = thick("gough-stewart").spec().clone();
    let home =
        pardyn::kinematics::PoseKinematics::new(&thick("gough-stewart"), &thick("gough-stewart").home_pose())
            .unwrap();
    for (i, leg) in turned.legs.as_mut().unwrap().iter_mut().enumerate() {
        let x0 = home.legs[i].a.normalize();
        let y0 = nalgebra::Vector3::z().cross(&x0).normalize();
        let y =
            nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(x0), 35f64.to_radians()) * y0;
        leg.u_axis = Some(y.into());
    }
    vec![
        ("thick hexaglide (6-PUS)", thick("hexaglide")),
        ("thick gough-stewart (6-UPS)", thick("gough-stewart")),
        ("thick servo hexapod, universal lower joints (6-RUS)", thick("servo-hexapod")),
        ("thick gough-stewart, joint axes turned 35 deg", Model::from_spec(&turned).unwrap()),
    ]
}

/// A skewed preset with the legs `flip` on the other elbow (a servo's crank zero turned by π, a
/// slider's stroke widened, to hold the other root), thick links (axial moments
/// near their bound, so that the spin is large) and, for `universal`, universal lower joints.
pub fn other_elbows(preset: &str, flip: &[usize], universal: bool) -> Model {
    let mut spec = skewed(preset).spec().clone();
    for (i, leg) in spec.legs.as_mut().unwrap().iter_mut().enumerate() {
        if flip.contains(&(i + 1)) {
            leg.elbow = Some(-leg.elbow.unwrap_or(1.0));
            // A servo's other root is near q = ±π from the preset's crank zero: measured from the
            // opposite direction it is near 0, within the preset's stroke and away from q = π.
            leg.crank_zero = leg.crank_zero.map(|e| [-e[0], -e[1], -e[2]]);
            let slider = leg.rail.is_some();
            leg.stroke = leg.stroke.map(|[lo, hi]| if slider { [2.0 * lo, 2.0 * hi] } else { [-2.0, 2.0] });
        }
        // Inclined rails: every 6-PUS rail 20° out of the base plane, legs 1–3 down and 4–6 up.
        leg.rail = leg.rail.map(|d| {
            let r = Vector3::from(d).normalize();
            let up = 20f64.to_radians();
            [r[0] * up.cos(), r[1] * up.cos(), up.sin() * (i as f64 - 2.5).signum()]
        });
    }
    for l in spec.link.iter_mut() {
        let i = l.inertia.unwrap();
        l.inertia = Some([1.2 * i[1], i[1], i[2]]);
    }
    let mechanism = spec.mechanism.as_mut().unwrap();
    mechanism.leg_spin = Some(LegSpin::Exact);
    if universal {
        mechanism.rus_lower_joint = Some(RusLowerJoint::Universal);
    }
    Model::from_spec(&spec).unwrap_or_else(|e| panic!("{preset} with legs {flip:?} on the other elbow: {e}"))
}

pub fn branched() -> Vec<(&'static str, Model)> {
    vec![
        ("servo hexapod, legs 2, 4, 6 on the other elbow", other_elbows("servo-hexapod", &[2, 4, 6], false)),
        (
            "servo hexapod, legs 1, 2, 5 on the other elbow, universal lower joints",
            other_elbows("servo-hexapod", &[1, 2, 5], true),
        ),
        (
            "hexaglide, every elbow flipped, inclined rails",
            other_elbows("hexaglide", &[1, 2, 3, 4, 5, 6], false),
        ),
        ("hexaglide, legs 1 and 4 flipped, inclined rails", other_elbows("hexaglide", &[1, 4], false)),
    ]
}

/// The Gough–Stewart preset's legs and strokes as its file gives them, and what the tests
/// compute from them without the library's kinematics ([`ClosedForm`], 6-UPS): the leg lengths
/// |x + R p_i − b_i| and the conditioning index, with the platform at pose x or at position `o`
/// and orientation `r`.
pub struct GoughStewart {
    pub closed: ClosedForm,
    pub strokes: Vec<[f64; 2]>,
}

impl GoughStewart {
    pub fn new() -> Self {
        let model = Model::preset("gough-stewart").unwrap();
        let closed = ClosedForm::of(&model);
        let strokes = closed.legs.iter().map(|l| l.stroke.unwrap()).collect();
        GoughStewart { closed, strokes }
    }

    pub fn lengths(&self, x: &Vector6<f64>) -> Vector6<f64> {
        self.closed.q(x)
    }

    /// The leg lengths with the platform at position `o` and orientation `r`.
    pub fn lengths_at(&self, o: &Vector3<f64>, r: &Rotation3<f64>) -> Vector6<f64> {
        self.closed.q_at(o, r)
    }

    pub fn condition(&self, x: &Vector6<f64>) -> f64 {
        self.closed.condition(x)
    }

    /// The conditioning index with the platform at position `o` and orientation `r`.
    pub fn condition_at(&self, o: &Vector3<f64>, r: &Rotation3<f64>) -> f64 {
        self.closed.condition_at(o, r)
    }

    /// Whether every leg is inside its stroke with the platform at `o`, `r`.
    pub fn inside_strokes_at(&self, o: &Vector3<f64>, r: &Rotation3<f64>) -> bool {
        let l = self.lengths_at(o, r);
        (0..6).all(|i| (self.strokes[i][0]..=self.strokes[i][1]).contains(&l[i]))
    }
}

/// One leg of [`ClosedForm`] at a pose: its actuator coordinate q on the file's elbow and the
/// other root, the link vector a from the lower joint to the platform joint, and the direction t
/// in which q moves the lower joint (none for a 6-UPS leg, whose q is |a|).
pub struct ClosedLeg {
    pub q: f64,
    pub other: f64,
    pub a: Vector3<f64>,
    pub t: Option<Vector3<f64>>,
}

/// A model's legs as its file gives them, and what the tests compute from them without the
/// library's kinematics (`docs/model/family-model.md`): the platform joints s_i = x + R p_i with
/// R = R_z(ψ) R_y(θ) R_x(φ); each leg's actuator coordinate, both roots in closed form and the
/// one its elbow's sign names (6-PUS: |s − b − q d| = L, a quadratic with a·d = elbow·√…; 6-RUS:
/// |s − b − h(cos q e + sin q f)| = L, A cos q + B sin q = C; 6-UPS: q = |s − b|); the rate map
/// J_C with rows [w_i; (R p_i) × w_i], w_i = a_i / (a_i · t_i) (a_i / |a_i| for a 6-UPS); the
/// conditioning index σ_max/σ_min of J_C D, D = diag(1, 1, 1, 1/ℓ, 1/ℓ, 1/ℓ) with ℓ the platform
/// joints' mean distance from P; and each leg's Type-I measure, |a·t| / (|a| |t|), or q/q_max
/// for a 6-UPS.
pub struct ClosedForm {
    pub legs: Vec<pardyn::model::LegSpec>,
    pub ell: f64,
}

impl ClosedForm {
    pub fn of(model: &Model) -> Self {
        let legs = model.spec().legs.clone().expect("a [[legs]] model");
        let ell = legs.iter().map(|l| Vector3::from(l.platform.unwrap()).norm()).sum::<f64>() / 6.0;
        ClosedForm { legs, ell }
    }

    /// R = R_z(ψ) R_y(θ) R_x(φ) of pose x.
    pub fn rotation(x: &Vector6<f64>) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Vector3::z_axis(), x[3])
            * Rotation3::from_axis_angle(&Vector3::y_axis(), x[4])
            * Rotation3::from_axis_angle(&Vector3::x_axis(), x[5])
    }

    /// Pose x as the platform's position and orientation.
    fn placed(x: &Vector6<f64>) -> (Vector3<f64>, Rotation3<f64>) {
        (Vector3::new(x[0], x[1], x[2]), Self::rotation(x))
    }

    /// The platform joints with the platform at position `o` and orientation `r`.
    fn joints_at(&self, o: &Vector3<f64>, r: &Rotation3<f64>) -> [Vector3<f64>; 6] {
        std::array::from_fn(|i| o + r * Vector3::from(self.legs[i].platform.unwrap()))
    }

    /// Leg i with its platform joint at s.
    pub fn leg_at(&self, s: &Vector3<f64>, i: usize) -> ClosedLeg {
        let leg = &self.legs[i];
        let b = Vector3::from(leg.base.unwrap());
        let w = s - b;
        let elbow = leg.elbow.unwrap_or(1.0);
        if let Some(d) = leg.rail {
            let (d, l) = (Vector3::from(d).normalize(), leg.link_length.unwrap());
            let root = (d.dot(&w).powi(2) - w.norm_squared() + l * l).sqrt();
            let (q, other) = (d.dot(&w) - elbow * root, d.dot(&w) + elbow * root);
            ClosedLeg { q, other, a: w - q * d, t: Some(d) }
        } else if let Some(axis) = leg.axis {
            let (k, l) = (Vector3::from(axis).normalize(), leg.link_length.unwrap());
            let e0 = Vector3::from(leg.crank_zero.unwrap());
            let e = (e0 - k * k.dot(&e0)).normalize();
            let f = k.cross(&e);
            let h = leg.crank_length.unwrap();
            let (ca, cb, cc) = (2.0 * h * w.dot(&e), 2.0 * h * w.dot(&f), w.norm_squared() + h * h - l * l);
            let (phase, spread) = (cb.atan2(ca), (cc / ca.hypot(cb)).acos());
            let wrap = |q: f64| {
                (q + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
            };
            let crank = |q: f64| h * (q.cos() * e + q.sin() * f);
            let sign = |q: f64| k.dot(&crank(q).cross(&(w - crank(q)))).signum();
            let roots = [wrap(phase + spread), wrap(phase - spread)];
            let (q, other) =
                if sign(roots[0]) == elbow { (roots[0], roots[1]) } else { (roots[1], roots[0]) };
            ClosedLeg { q, other, a: w - crank(q), t: Some(k.cross(&crank(q))) }
        } else {
            ClosedLeg { q: w.norm(), other: f64::NAN, a: w, t: None }
        }
    }

    pub fn legs_at(&self, x: &Vector6<f64>) -> [ClosedLeg; 6] {
        let (o, r) = Self::placed(x);
        self.legs_placed(&o, &r)
    }

    fn legs_placed(&self, o: &Vector3<f64>, r: &Rotation3<f64>) -> [ClosedLeg; 6] {
        let s = self.joints_at(o, r);
        std::array::from_fn(|i| self.leg_at(&s[i], i))
    }

    /// The actuator coordinates at pose x.
    pub fn q(&self, x: &Vector6<f64>) -> Vector6<f64> {
        let (o, r) = Self::placed(x);
        self.q_at(&o, &r)
    }

    /// The actuator coordinates with the platform at position `o` and orientation `r`.
    pub fn q_at(&self, o: &Vector3<f64>, r: &Rotation3<f64>) -> Vector6<f64> {
        let legs = self.legs_placed(o, r);
        Vector6::from_fn(|i, _| legs[i].q)
    }

    /// J_C D at pose x.
    pub fn scaled_rate_map(&self, x: &Vector6<f64>) -> nalgebra::Matrix6<f64> {
        let (o, r) = Self::placed(x);
        self.scaled_rate_map_at(&o, &r)
    }

    /// J_C D with the platform at position `o` and orientation `r`.
    fn scaled_rate_map_at(&self, o: &Vector3<f64>, r: &Rotation3<f64>) -> nalgebra::Matrix6<f64> {
        let legs = self.legs_placed(o, r);
        nalgebra::Matrix6::from_fn(|i, c| {
            let ClosedLeg { a, t, .. } = &legs[i];
            let w = match t {
                Some(t) => a / a.dot(t),
                None => a.normalize(),
            };
            let m = (r * Vector3::from(self.legs[i].platform.unwrap())).cross(&w) / self.ell;
            if c < 3 { w[c] } else { m[c - 3] }
        })
    }

    pub fn condition(&self, x: &Vector6<f64>) -> f64 {
        let (o, r) = Self::placed(x);
        self.condition_at(&o, &r)
    }

    /// The conditioning index with the platform at position `o` and orientation `r`.
    pub fn condition_at(&self, o: &Vector3<f64>, r: &Rotation3<f64>) -> f64 {
        let s = self.scaled_rate_map_at(o, r).singular_values();
        s.max() / s.min()
    }

    /// Each leg's Type-I measure at pose x, with the strokes `strokes`.
    pub fn measure(&self, x: &Vector6<f64>, strokes: &[[f64; 2]]) -> [f64; 6] {
        let legs = self.legs_at(x);
        std::array::from_fn(|i| match legs[i].t {
            Some(t) => legs[i].a.dot(&t).abs() / (legs[i].a.norm() * t.norm()),
            None => legs[i].q / strokes[i][1],
        })
    }
}
