//! Contact with obstacles (`snake_core::contact`, docs/model.md §12): the link wrenches against
//! an independent evaluation of the contact law (every contact circle against every obstacle,
//! no culling, friction along the contact's tangent), forward dynamics with contacts against the
//! reference formulation, the static penetration under a constant load, the energy of
//! undamped frictionless contact, the dissipation of friction and damping, culling that changes
//! nothing, and named errors.

mod common;

use common::reference::Reference;
use common::{Rng, random_params, rel_err, to_dyn};
use nalgebra::{DVector, SVector, Vector2};
use snakepf::{
    ContactParams, Contacts, Friction, GivenLoads, Ground, LinkWrenches, Obstacle, RobotParams,
    Snake, SnakeError,
};

/// A random contact law.
fn random_law(rng: &mut Rng) -> ContactParams {
    ContactParams {
        stiffness: rng.uniform(1e4, 1e6),
        exponent: rng.uniform(1.0, 2.0),
        dissipation: rng.uniform(0.0, 5.0),
        friction: rng.uniform(0.0, 1.0),
        smoothing: rng.uniform(0.01, 0.1),
        link_radius: rng.uniform(0.01, 0.05),
        points_per_link: 2 + (rng.next_u64() % 5) as usize,
    }
}

/// Pegs and walls pressed into the robot at `(q, ·)`: one peg per link just inside a random
/// point of its side, one wall under the tail link, and pegs far away that touch nothing.
fn obstacles_touching(
    reference: &Reference,
    params: &RobotParams,
    law: &ContactParams,
    q: &DVector<f64>,
    rng: &mut Rng,
) -> Vec<Obstacle> {
    let (x, y) = reference.positions(q);
    let theta = reference.angles(q);
    let (l, r) = (params.half_length, law.link_radius);
    let mut out = Vec::new();
    for i in 0..params.n_links {
        let (s, c) = theta[i].sin_cos();
        // At one of the link's contact circles, so that the peg overlaps it.
        let j = rng.next_u64() % law.points_per_link as u64;
        let along = -l + 2.0 * l * j as f64 / (law.points_per_link - 1) as f64;
        let side = if rng.uniform(0.0, 1.0) < 0.5 {
            1.0
        } else {
            -1.0
        };
        let radius = rng.uniform(0.01, 0.1);
        let gap = r + radius - rng.uniform(0.0, 0.5 * r);
        out.push(Obstacle::Circle {
            center: [
                x[i] + c * along - side * s * gap,
                y[i] + s * along + side * c * gap,
            ],
            radius,
        });
    }
    let (s, c) = theta[0].sin_cos();
    let depth = r - rng.uniform(0.0, 0.5 * r);
    let (bx, by) = (x[0] + s * depth, y[0] - c * depth);
    out.push(Obstacle::Segment {
        from: [bx - 2.0 * l * c, by - 2.0 * l * s],
        to: [bx + 2.0 * l * c, by + 2.0 * l * s],
    });
    for k in 0..20 {
        out.push(Obstacle::Circle {
            center: [x[0] + 50.0 + k as f64, y[0] - 30.0],
            radius: 0.5,
        });
    }
    out
}

/// The contact wrenches `(f_x, f_y, τ)` per link, from the formulas of the issue with the
/// reference's kinematics: every contact circle of every link against every obstacle.
fn contact_wrenches(
    reference: &Reference,
    law: &ContactParams,
    obstacles: &[Obstacle],
    q: &DVector<f64>,
    qd: &DVector<f64>,
) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
    let n = q.len() - 2;
    let l = reference_half_length(reference, q);
    let (x, y) = reference.positions(q);
    let theta = reference.angles(q);
    let omega = reference.angles(qd);
    let (jx, jy) = reference.jacobians(q);
    let (vx, vy) = (&jx * qd, &jy * qd);
    let (mut fx, mut fy, mut tz) = (DVector::zeros(n), DVector::zeros(n), DVector::zeros(n));
    let k = law.points_per_link;
    let r = law.link_radius;
    for i in 0..n {
        let (s, c) = theta[i].sin_cos();
        for j in 0..k {
            let sj = -l + 2.0 * l * j as f64 / (k - 1) as f64;
            let (cx, cy) = (x[i] + sj * c, y[i] + sj * s);
            for obstacle in obstacles {
                let (px, py, reach) = match *obstacle {
                    Obstacle::Circle { center, radius } => (center[0], center[1], r + radius),
                    Obstacle::Segment { from, to } => {
                        let (ux, uy) = (to[0] - from[0], to[1] - from[1]);
                        let t = (((cx - from[0]) * ux + (cy - from[1]) * uy) / (ux * ux + uy * uy))
                            .clamp(0.0, 1.0);
                        (from[0] + t * ux, from[1] + t * uy, r)
                    }
                };
                let d = (cx - px).hypot(cy - py);
                let delta = reach - d;
                if delta <= 0.0 {
                    continue;
                }
                let (nx, ny) = ((cx - px) / d, (cy - py) / d);
                // Contact point x = c − r n, its arm from the centre of mass and velocity.
                let (ax, ay) = (sj * c - r * nx, sj * s - r * ny);
                let (wx, wy) = (vx[i] - omega[i] * ay, vy[i] + omega[i] * ax);
                let rate = -(nx * wx + ny * wy);
                let f_n =
                    (law.stiffness * delta.powf(law.exponent) * (1.0 + law.dissipation * rate))
                        .max(0.0);
                // Slip along the contact's tangent (−n_y, n_x).
                let slip = -ny * wx + nx * wy;
                let f_t = -law.friction * f_n * (slip.abs() / law.smoothing).tanh() * slip.signum();
                let (gx, gy) = (f_n * nx - f_t * ny, f_n * ny + f_t * nx);
                fx[i] += gx;
                fy[i] += gy;
                tz[i] += ax * gy - ay * gx;
            }
        }
    }
    (fx, fy, tz)
}

/// Half a link's length from the reference's positions (links 0 and 1's centres are
/// `l (t_0 + t_1)` apart).
fn reference_half_length(reference: &Reference, q: &DVector<f64>) -> f64 {
    let (x, y) = reference.positions(q);
    let theta = reference.angles(q);
    let (tx, ty) = (
        theta[0].cos() + theta[1].cos(),
        theta[0].sin() + theta[1].sin(),
    );
    ((x[1] - x[0]) * tx + (y[1] - y[0]) * ty) / (tx * tx + ty * ty)
}

fn agrees_with_the_independent_evaluation<const N: usize, const J: usize, const D: usize>(
    seed: u64,
) {
    let mut rng = Rng::new(seed);
    let mut touching = 0;
    for case in 0..10 {
        let params = random_params(&mut rng, N);
        let law = random_law(&mut rng);
        let robot = Snake::<N, J, D>::new(params).unwrap();
        let reference = Reference::new(params);
        // Mild shapes (joint angles within ±1 rad), so that the pegs touch the links they
        // were placed at.
        let mut q = rng.vector::<D>(-1.0, 1.0);
        q[D - 2] = rng.uniform(-5.0, 5.0);
        let qd = rng.vector::<D>(-1.0, 1.0);
        let mut obstacles = obstacles_touching(&reference, &params, &law, &to_dyn(&q), &mut rng);
        let given = obstacles.clone();
        let contacts = Contacts::new(&mut obstacles, law).unwrap();
        let wrenches = robot.link_wrenches(&contacts, &q, &qd);
        let (fx, fy, tz) = contact_wrenches(&reference, &law, &given, &to_dyn(&q), &to_dyn(&qd));
        let ours: Vec<f64> = (0..N)
            .flat_map(|i| [wrenches.force[i].x, wrenches.force[i].y, wrenches.torque[i]])
            .collect();
        let theirs: Vec<f64> = (0..N).flat_map(|i| [fx[i], fy[i], tz[i]]).collect();
        let error = rel_err(ours.iter(), theirs.iter());
        assert!(
            error < 1e-12,
            "N={N}, case {case}: wrenches off by {error:e}"
        );
        touching += usize::from(theirs.iter().any(|&f| f != 0.0));

        let torques = rng.vector::<J>(-1.0, 1.0);
        let qdd = robot
            .forward_dynamics_in(&contacts, &q, &qd, &torques)
            .unwrap();
        let none = vec![nalgebra::Matrix2::zeros(); N];
        let expected = reference.forward_dynamics_loaded(
            &to_dyn(&q),
            &to_dyn(&qd),
            &to_dyn(&torques),
            &fx,
            &fy,
            &tz,
            &none,
            &vec![0.0; N],
        );
        let error = rel_err(qdd.iter(), expected.iter());
        assert!(error < 1e-10, "N={N}, case {case}: q̈ off by {error:e}");
    }
    assert_eq!(touching, 10, "every case should have contacts");
}

#[test]
fn contact_wrenches_and_dynamics_agree_with_the_independent_evaluation() {
    agrees_with_the_independent_evaluation::<2, 1, 4>(41);
    agrees_with_the_independent_evaluation::<4, 3, 6>(42);
    agrees_with_the_independent_evaluation::<9, 8, 11>(43);
}

/// The paper's robot without ground friction.
fn floating() -> RobotParams {
    RobotParams::paper().with_ground(Ground::viscous(Friction { ct: 0.0, cn: 0.0 }))
}

/// One classical RK4 step of `q̈ = f(q, q̇)`.
fn rk4<const D: usize>(
    f: impl Fn(&SVector<f64, D>, &SVector<f64, D>) -> SVector<f64, D>,
    q: &mut SVector<f64, D>,
    qd: &mut SVector<f64, D>,
    h: f64,
) {
    let (q0, v0) = (*q, *qd);
    let a1 = f(&q0, &v0);
    let (q1, v1) = (q0 + v0 * (h / 2.0), v0 + a1 * (h / 2.0));
    let a2 = f(&q1, &v1);
    let (q2, v2) = (q0 + v1 * (h / 2.0), v0 + a2 * (h / 2.0));
    let a3 = f(&q2, &v2);
    let (q3, v3) = (q0 + v2 * h, v0 + a3 * h);
    let a4 = f(&q3, &v3);
    *q = q0 + (v0 + v1 * 2.0 + v2 * 2.0 + v3) * (h / 6.0);
    *qd = v0 + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0);
}

#[test]
fn a_constant_load_sinks_each_contact_by_the_static_penetration() {
    // A straight robot along x pressed down onto a floor wall by the same force on every link;
    // two contact circles per link share each link's load. Ground friction and the contact's
    // dissipation bring it to rest.
    for exponent in [1.0, 1.5] {
        let law = ContactParams {
            exponent,
            points_per_link: 2,
            friction: 0.0,
            ..ContactParams::default()
        };
        let push = 10.0; // N per link
        let mut floor = [Obstacle::Segment {
            from: [-5.0, -law.link_radius],
            to: [5.0, -law.link_radius],
        }];
        let contacts = Contacts::new(&mut floor, law).unwrap();
        let load = GivenLoads {
            wrenches: LinkWrenches::from_forces([Vector2::new(0.0, -push); 4]),
            added_inertia: None,
        };
        let robot = <snakepf::snake!(4)>::new(RobotParams::paper()).unwrap();
        let world = (&contacts, &load);
        let (mut q, mut qd) = (SVector::<f64, 6>::zeros(), SVector::<f64, 6>::zeros());
        for _ in 0..20_000 {
            rk4(
                |q, qd| {
                    robot
                        .forward_dynamics_in(&world, q, qd, &SVector::zeros())
                        .unwrap()
                },
                &mut q,
                &mut qd,
                1e-4,
            );
        }
        let expected = (push / 2.0 / law.stiffness).powf(1.0 / exponent);
        let report = robot.with_link_kinematics(&q, &qd, |links| contacts.report(links));
        assert_eq!(report.contacts, 8);
        let depth = -q[5];
        assert!(
            (depth - expected).abs() < 1e-9 * expected
                && (report.max_depth - expected).abs() < 1e-9 * expected,
            "p = {exponent}: sank {depth:e} m (deepest {:e}), expected {expected:e}",
            report.max_depth
        );
        for force in report.normal_force {
            assert!((force - push).abs() < 1e-6 * push, "{force}");
        }
        // 10 N per link sinks the default law's circles 1 mm or less: under 5 % of r.
        assert!(expected < 0.05 * law.link_radius || exponent == 1.0);
    }
}

/// Kinetic energy `½ q̇ᵀ G q̇` plus the contacts' potential `Σ k δ^(p+1)/(p+1)`.
fn energy(
    robot: &Snake<4, 3, 6>,
    reference: &Reference,
    contacts: &Contacts<&mut [Obstacle; 3]>,
    q: &SVector<f64, 6>,
    qd: &SVector<f64, 6>,
) -> f64 {
    let g = reference.mass_matrix(&to_dyn(q));
    let v = to_dyn(qd);
    let kinetic = 0.5 * (v.transpose() * g * &v)[(0, 0)];
    let law = contacts.params();
    let mut potential = 0.0;
    robot.with_link_kinematics(q, qd, |links| {
        contacts.for_each_contact(links, |c| {
            potential += law.stiffness * c.depth.powf(law.exponent + 1.0) / (law.exponent + 1.0);
        });
    });
    kinetic + potential
}

/// A floating robot thrown, turning and flexing, into a row of pegs and a wall; returns the
/// energy at every step and the largest normal force seen.
fn throw_into_obstacles(law: ContactParams, step: f64) -> (Vec<f64>, f64) {
    let params = floating();
    let robot = Snake::<4, 3, 6>::new(params).unwrap();
    let reference = Reference::new(params);
    let mut world = [
        Obstacle::Circle {
            center: [0.45, 0.05],
            radius: 0.03,
        },
        Obstacle::Circle {
            center: [0.45, -0.12],
            radius: 0.05,
        },
        Obstacle::Segment {
            from: [-1.0, -0.16],
            to: [1.0, -0.16],
        },
    ];
    let contacts = Contacts::new(&mut world, law).unwrap();
    let mut q = SVector::<f64, 6>::from([0.3, -0.2, 0.1, 0.0, 0.0, 0.0]);
    let mut qd = SVector::<f64, 6>::from([0.5, -0.4, 0.8, 0.3, 0.6, -0.25]);
    let (mut energies, mut largest) = (Vec::new(), 0.0f64);
    for _ in 0..(0.8 / step).round() as usize {
        energies.push(energy(&robot, &reference, &contacts, &q, &qd));
        let report = robot.with_link_kinematics(&q, &qd, |links| contacts.report(links));
        largest = largest.max(report.normal_force.iter().sum());
        rk4(
            |q, qd| {
                robot
                    .forward_dynamics_in(&contacts, q, qd, &SVector::zeros())
                    .unwrap()
            },
            &mut q,
            &mut qd,
            step,
        );
    }
    (energies, largest)
}

#[test]
fn undamped_frictionless_contact_keeps_the_energy() {
    // The drift is RK4's error, shrinking with the step at the order the force's smoothness
    // where a contact starts allows: `δ^p` has `p − 1` continuous derivatives there, so Hertz's
    // 1.5 converges faster than h, the quadratic law faster still (the linear law's kink, only
    // at order one, is not tested).
    for (exponent, bound, ratio) in [(1.5, 1e-6, 3.0), (2.0, 1e-9, 6.0)] {
        let law = ContactParams {
            dissipation: 0.0,
            friction: 0.0,
            exponent,
            // The same force at 3 cm (the default link radius) for both laws.
            stiffness: 1e6 * 0.03f64.powf(exponent - 1.5),
            ..ContactParams::default()
        };
        let drift = |step| {
            let (energies, largest) = throw_into_obstacles(law, step);
            assert!(
                largest > 1.0,
                "the robot should hit the obstacles (largest force {largest} N)"
            );
            let first = energies[0];
            energies
                .iter()
                .map(|e| (e - first).abs())
                .fold(0.0, f64::max)
                / first
        };
        let (coarse, fine) = (drift(4e-5), drift(2e-5));
        assert!(
            fine < bound && coarse / fine > ratio,
            "p = {exponent}: the energy drifted by {coarse:e} at h = 40 µs, {fine:e} at 20 µs"
        );
    }
}

#[test]
fn friction_and_damping_only_dissipate() {
    let law = ContactParams {
        dissipation: 5.0,
        friction: 0.5,
        ..ContactParams::default()
    };
    let (energies, largest) = throw_into_obstacles(law, 2e-5);
    assert!(largest > 1.0, "largest force {largest} N");
    // Non-increasing up to RK4's error away from contact (1e-10 of the energy per step).
    for (k, pair) in energies.windows(2).enumerate() {
        assert!(
            pair[1] <= pair[0] + 1e-9 * pair[0],
            "energy rose at step {k}: {pair:?}"
        );
    }
    let lost = 1.0 - energies.last().unwrap() / energies[0];
    assert!(
        lost > 0.01,
        "the contacts should dissipate energy, lost {lost}"
    );
}

#[test]
fn far_obstacles_add_nothing_and_cost_no_contacts() {
    let robot = Snake::<4, 3, 6>::new(RobotParams::paper()).unwrap();
    let mut pegs: Vec<Obstacle> = (0..1000)
        .map(|k| Obstacle::Circle {
            center: [2.0 + 0.1 * (k % 40) as f64, -2.0 + 0.1 * (k / 40) as f64],
            radius: 0.02,
        })
        .collect();
    let contacts = Contacts::new(&mut pegs, ContactParams::default()).unwrap();
    let (q, qd) = (SVector::<f64, 6>::zeros(), SVector::<f64, 6>::repeat(0.3));
    let torques = SVector::<f64, 3>::new(0.1, -0.2, 0.3);
    assert_eq!(
        robot
            .forward_dynamics_in(&contacts, &q, &qd, &torques)
            .unwrap(),
        robot.forward_dynamics(&q, &qd, &torques).unwrap()
    );
    // Moved into the field, the robot touches some of them.
    let mut inside = q;
    inside[4] = 2.5;
    inside[5] = -1.0;
    let report = robot.with_link_kinematics(&inside, &qd, |links| contacts.report(links));
    assert!(report.contacts > 0 && report.max_depth > 0.0);
}

#[test]
fn bad_worlds_are_errors_naming_the_field() {
    let field = |error: SnakeError| error.to_string();
    let mut zero_wall = [
        Obstacle::Circle {
            center: [0.0, 1.0],
            radius: 0.1,
        },
        Obstacle::Segment {
            from: [1.0, 1.0],
            to: [1.0, 1.0],
        },
    ];
    let error = Contacts::new(&mut zero_wall, ContactParams::default()).unwrap_err();
    assert!(
        field(error).contains("world.obstacles[1].segment.to"),
        "{error}"
    );
    let mut negative = [Obstacle::Circle {
        center: [0.0, 1.0],
        radius: -0.1,
    }];
    let error = Contacts::new(&mut negative, ContactParams::default()).unwrap_err();
    assert!(
        field(error).contains("world.obstacles[0].circle.radius"),
        "{error}"
    );
    let mut not_finite = [Obstacle::Circle {
        center: [f64::NAN, 1.0],
        radius: 0.1,
    }];
    let error = Contacts::new(&mut not_finite, ContactParams::default()).unwrap_err();
    assert!(
        field(error).contains("world.obstacles[0].circle.center"),
        "{error}"
    );
    let cases: [(&str, ContactParams); 5] = [
        (
            "world.contact.stiffness",
            ContactParams {
                stiffness: -1.0,
                ..Default::default()
            },
        ),
        (
            "world.contact.exponent",
            ContactParams {
                exponent: 0.5,
                ..Default::default()
            },
        ),
        (
            "world.contact.points_per_link",
            ContactParams {
                points_per_link: 1,
                ..Default::default()
            },
        ),
        (
            "world.contact.link_radius",
            ContactParams {
                link_radius: 0.0,
                ..Default::default()
            },
        ),
        (
            "world.contact.smoothing",
            ContactParams {
                smoothing: f64::NAN,
                ..Default::default()
            },
        ),
    ];
    for (name, law) in cases {
        let error = Contacts::new(&mut [], law).unwrap_err();
        assert_eq!(
            error.field_path().map(|f| f.to_string()).as_deref(),
            Some(name),
            "{error}"
        );
    }
}
