//! Inverse dynamics: the joint torques a motion needs, by the recursive Newton–Euler
//! algorithm (RNEA) on the standard-DH chain, with the arm's published link masses,
//! centres of mass and inertias and a rigid load on the flange (tool and part).
//!
//! ## Method
//! Standard DH, every quantity in the frame of its link (frame i is fixed to link i and
//! joint i turns about z of frame i−1), as in Corke, *Robotics, Vision and Control*
//! (§9.2 "Recursive Newton–Euler", the form `rne` uses in Robotics Toolbox for
//! Python). Forward pass from the base: angular velocity and acceleration, the linear
//! acceleration of each frame origin and of each centre of mass, with gravity as an
//! upward acceleration of the base. Backward pass from the flange: the force and moment
//! each link needs, the joint torque being the moment about the joint axis. Motor
//! inertia and friction are not modelled (UR does not publish them); the rated torques
//! they are compared with are the joints' peak torques.
//!
//! Checked against Robotics Toolbox for Python's `DHRobot.rne` with the same parameters
//! (`tests/data/dynamics/`, made by `scripts/rtb_rne_reference.py`).
//!
//! ## Sources of the numbers
//! - Masses and centres of mass (in DH frame i, metres): Universal Robots, "DH
//!   Parameters for calculations of kinematics and dynamics" (universal-robots.com,
//!   support article; CB3 and e-Series tables). The UR10 row equals Robotics Toolbox's
//!   `models.DH.UR10()` (`mass`, `center_of_mass`), which the reference test checks.
//! - Inertias about the centre of mass (kg·m², DH frame i): UR10 from the same article
//!   as Robotics Toolbox's `UR10()` carries it. UR does not publish CB3 UR3/UR5
//!   inertias (Robotics Toolbox: "no inertia available"): those links are point masses
//!   at their centres of mass. UR10e: its links share the UR10's geometry (same link
//!   lengths within 1 mm, same centres of mass), so the UR10 tensors scaled by the mass
//!   ratio are used; an estimate, said so in [`ArmDynamics::inertia_source`].
//! - Rated (peak) joint torques and rated payloads: the robot model's
//!   ([`RobotPreset::rated_torque_nm`], [`RobotPreset::rated_payload_kg`], with their
//!   sources), which the simulation's servo caps also use.

use crate::math::{Iso3, Joints, Matrix3, Vector3};
use crate::model::{RobotModel, RobotPreset, RobotSource};

use super::fk::alpha_sin_cos;

/// Standard gravity (m/s²).
pub const G_M_S2: f64 = 9.80665;

/// One link's inertial parameters, in its DH frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkInertia {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Centre of mass in the link's DH frame (m).
    pub com_m: Vector3<f64>,
    /// Inertia tensor about the centre of mass, DH-frame axes (kg·m²).
    pub inertia_kg_m2: Matrix3<f64>,
}

impl LinkInertia {
    /// A point mass at `com_m`.
    pub fn point(mass_kg: f64, com_m: [f64; 3]) -> Self {
        Self {
            mass_kg,
            com_m: Vector3::from(com_m),
            inertia_kg_m2: Matrix3::zeros(),
        }
    }

    /// The same body expressed in the frame `to_from_this` maps from.
    pub fn moved(&self, to_from_this: &Iso3) -> LinkInertia {
        let r = *to_from_this.rotation.to_rotation_matrix().matrix();
        LinkInertia {
            mass_kg: self.mass_kg,
            com_m: r * self.com_m + to_from_this.translation.vector,
            inertia_kg_m2: r * self.inertia_kg_m2 * r.transpose(),
        }
    }

    /// This body and `other` (both in the same frame) as one rigid body: total mass,
    /// combined centre of mass, inertias moved to it (parallel-axis theorem).
    pub fn combined(&self, other: &LinkInertia) -> LinkInertia {
        let m = self.mass_kg + other.mass_kg;
        if m <= 0.0 {
            return *self;
        }
        let c = (self.com_m * self.mass_kg + other.com_m * other.mass_kg) / m;
        let shift = |b: &LinkInertia| {
            let d = b.com_m - c;
            b.inertia_kg_m2 + (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * b.mass_kg
        };
        LinkInertia {
            mass_kg: m,
            com_m: c,
            inertia_kg_m2: shift(self) + shift(other),
        }
    }
}

/// A rigid load on the flange (tool, part), in the flange frame (= DH frame 6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlangeLoad {
    /// The load's inertial parameters in the flange frame.
    pub body: LinkInertia,
}

impl FlangeLoad {
    /// No load.
    pub fn none() -> Self {
        Self {
            body: LinkInertia::point(0.0, [0.0; 3]),
        }
    }

    /// A solid cylinder of `mass_kg` along the flange z axis from `z0_m` to `z1_m`, of
    /// radius `radius_m` (a gripper body).
    pub fn cylinder(mass_kg: f64, radius_m: f64, z0_m: f64, z1_m: f64) -> Self {
        let l = (z1_m - z0_m).abs();
        let axial = 0.5 * mass_kg * radius_m * radius_m;
        let perp = mass_kg * (3.0 * radius_m * radius_m + l * l) / 12.0;
        Self {
            body: LinkInertia {
                mass_kg,
                com_m: Vector3::new(0.0, 0.0, 0.5 * (z0_m + z1_m)),
                inertia_kg_m2: Matrix3::from_diagonal(&Vector3::new(perp, perp, axial)),
            },
        }
    }

    /// A solid cube of side `side_m` and `mass_kg` centred at `centre_flange_m`.
    pub fn cube(mass_kg: f64, side_m: f64, centre_flange_m: Vector3<f64>) -> Self {
        let i = mass_kg * side_m * side_m / 6.0;
        Self {
            body: LinkInertia {
                mass_kg,
                com_m: centre_flange_m,
                inertia_kg_m2: Matrix3::identity() * i,
            },
        }
    }

    /// This load and `other` as one.
    pub fn with(&self, other: &FlangeLoad) -> FlangeLoad {
        FlangeLoad {
            body: self.body.combined(&other.body),
        }
    }

    /// Mass (kg).
    pub fn mass_kg(&self) -> f64 {
        self.body.mass_kg
    }
}

/// The arm's inertial parameters and ratings (module docs: sources).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmDynamics {
    /// Links 1–6, each in its DH frame.
    pub links: [LinkInertia; 6],
    /// Rated (peak) torque per joint (N·m).
    pub rated_torque_nm: [f64; 6],
    /// Rated payload, tool included (kg).
    pub rated_payload_kg: f64,
}

/// UR10 (CB3) link inertias about the centre of mass (kg·m²), as Robotics Toolbox's
/// `models.DH.UR10()` carries UR's published values (row-major).
const UR10_INERTIA: [[f64; 9]; 6] = [
    [
        0.0341, 0.0, -0.0043, 0.0, 0.0353, 0.0001, -0.0043, 0.0001, 0.0216,
    ],
    [
        0.0281, 0.0001, -0.0156, 0.0001, 0.7707, 0.0, -0.0156, 0.0, 0.7694,
    ],
    [
        0.0101, 0.0001, 0.0092, 0.0001, 0.3093, 0.0, 0.0092, 0.0, 0.3065,
    ],
    [0.0030, 0.0, 0.0, 0.0, 0.0022, -0.0002, 0.0, -0.0002, 0.0026],
    [0.0030, 0.0, 0.0, 0.0, 0.0022, -0.0002, 0.0, -0.0002, 0.0026],
    [0.0, 0.0, 0.0, 0.0, 0.0004, 0.0, 0.0, 0.0, 0.0003],
];

/// UR10 (CB3) masses (kg) and centres of mass (m, DH frame i).
const UR10_MASS: [f64; 6] = [7.1, 12.7, 4.27, 2.0, 2.0, 0.365];
const UR10_COM: [[f64; 3]; 6] = [
    [0.021, 0.0, 0.027],
    [0.38, 0.0, 0.158],
    [0.24, 0.0, 0.068],
    [0.0, 0.007, 0.018],
    [0.0, 0.007, 0.018],
    [0.0, 0.0, -0.026],
];

impl ArmDynamics {
    /// The published parameters of a preset (module docs).
    pub fn of_preset(preset: RobotPreset) -> Self {
        let point_links = |mass: [f64; 6], com: [[f64; 3]; 6]| {
            std::array::from_fn(|i| LinkInertia::point(mass[i], com[i]))
        };
        let ur10_tensors = |mass: [f64; 6], com: [[f64; 3]; 6], scale_by_mass: bool| {
            std::array::from_fn(|i| {
                let k = if scale_by_mass {
                    mass[i] / UR10_MASS[i]
                } else {
                    1.0
                };
                LinkInertia {
                    mass_kg: mass[i],
                    com_m: Vector3::from(com[i]),
                    inertia_kg_m2: Matrix3::from_row_slice(&UR10_INERTIA[i]) * k,
                }
            })
        };
        match preset {
            RobotPreset::Ur3 => Self {
                links: point_links(
                    [2.0, 3.42, 1.26, 0.8, 0.8, 0.35],
                    [
                        [0.0, -0.02, 0.0],
                        [0.13, 0.0, 0.1157],
                        [0.05, 0.0, 0.0238],
                        [0.0, 0.0, 0.01],
                        [0.0, 0.0, 0.01],
                        [0.0, 0.0, -0.02],
                    ],
                ),
                rated_torque_nm: preset.rated_torque_nm(),
                rated_payload_kg: preset.rated_payload_kg(),
            },
            RobotPreset::Ur5 => Self {
                links: point_links(
                    [3.7, 8.393, 2.33, 1.219, 1.219, 0.1879],
                    [
                        [0.0, -0.02561, 0.00193],
                        [0.2125, 0.0, 0.11336],
                        [0.15, 0.0, 0.0265],
                        [0.0, -0.0018, 0.01634],
                        [0.0, 0.0018, 0.01634],
                        [0.0, 0.0, -0.001159],
                    ],
                ),
                rated_torque_nm: preset.rated_torque_nm(),
                rated_payload_kg: preset.rated_payload_kg(),
            },
            RobotPreset::Ur10 => Self {
                links: ur10_tensors(UR10_MASS, UR10_COM, false),
                rated_torque_nm: preset.rated_torque_nm(),
                rated_payload_kg: preset.rated_payload_kg(),
            },
            RobotPreset::Ur10e => Self {
                links: ur10_tensors([7.369, 13.051, 3.989, 2.1, 1.98, 0.615], UR10_COM, true),
                rated_torque_nm: preset.rated_torque_nm(),
                rated_payload_kg: preset.rated_payload_kg(),
            },
        }
    }

    /// Where the inertia tensors come from, in words.
    pub fn inertia_source(model: &RobotModel) -> &'static str {
        match model.preset() {
            Some(RobotPreset::Ur10) => "UR's published tensors",
            Some(RobotPreset::Ur10e) => "the UR10's tensors scaled by link mass (estimate)",
            Some(RobotPreset::Ur3 | RobotPreset::Ur5) => "point masses (UR publishes no tensors)",
            None => "the URDF's <inertial> elements",
        }
    }

    /// The parameters of `model`: a preset's published ones, or a URDF's inertials with
    /// the joints' efforts as rated torques and `[robot] rated_payload`. `Err` says
    /// what the description lacks.
    pub fn of_model(model: &RobotModel) -> Result<Self, &'static str> {
        let arm = match &model.source {
            RobotSource::Preset(p) => return Ok(Self::of_preset(*p)),
            RobotSource::Urdf(a) => a,
        };
        let inertias = arm
            .inertias
            .as_ref()
            .ok_or("the URDF has no <inertial> with mass on every moving link")?;
        let rated_torque_nm = model
            .rated_torque_nm
            .ok_or("the URDF gives no <limit effort> (or 0) on some joint")?;
        let rated_payload_kg = model
            .rated_payload_kg
            .ok_or("the cell gives no [robot] rated_payload for the URDF arm")?;
        let links = std::array::from_fn(|i| {
            let b = &inertias[i];
            let l = LinkInertia {
                mass_kg: b.mass_kg,
                com_m: Vector3::from(b.com_m),
                inertia_kg_m2: Matrix3::from_fn(|r, c| b.inertia_kg_m2[r][c]),
            };
            match (&model.dh6_from_flange, i) {
                (Some(f), 5) => l.moved(f),
                _ => l,
            }
        });
        Ok(Self {
            links,
            rated_torque_nm,
            rated_payload_kg,
        })
    }
}

/// Scratch-free RNEA output: the joint torques and the flange frame's motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InverseDynamics {
    /// Joint torques (N·m), joint 1 first.
    pub torque_nm: Joints,
    /// Angular velocity of the flange, flange frame (rad/s).
    pub flange_omega: Vector3<f64>,
    /// Angular acceleration of the flange, flange frame (rad/s²).
    pub flange_omega_dot: Vector3<f64>,
    /// Linear acceleration of the flange origin, flange frame, *without* gravity
    /// (m/s²).
    pub flange_accel: Vector3<f64>,
    /// Gravity in the flange frame (m/s²).
    pub gravity_flange: Vector3<f64>,
}

impl InverseDynamics {
    /// Acceleration of a point fixed to the flange at `p_flange` (m), flange frame,
    /// without gravity (m/s²).
    pub fn point_accel(&self, p_flange: &Vector3<f64>) -> Vector3<f64> {
        self.flange_accel
            + self.flange_omega_dot.cross(p_flange)
            + self.flange_omega.cross(&self.flange_omega.cross(p_flange))
    }
}

/// The joint torques that move `model` along `(q, qd, qdd)` with `load` on the flange,
/// under gravity `gravity_base` (m/s², in the robot's base frame; `[0, 0, −g]` for an
/// upright arm). Allocation-free.
pub fn inverse_dynamics(
    model: &RobotModel,
    arm: &ArmDynamics,
    load: &FlangeLoad,
    q: &Joints,
    qd: &Joints,
    qdd: &Joints,
    gravity_base: &Vector3<f64>,
) -> InverseDynamics {
    let z = Vector3::z();
    // Per link: R = rotation of frame i in frame i−1, p = origin of frame i from
    // origin i−1 in frame i.
    let mut rot = [Matrix3::identity(); 6];
    let mut p = [Vector3::zeros(); 6];
    for i in 0..6 {
        let row = &model.dh[i];
        let (st, ct) = (q[i] + row.theta_offset_rad).sin_cos();
        let (sa, ca) = alpha_sin_cos(row.alpha_rad);
        rot[i] = Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca);
        p[i] = Vector3::new(row.a_m, row.d_m * sa, row.d_m * ca);
    }
    let mut links = arm.links;
    let load_body = match &model.dh6_from_flange {
        None => load.body,
        Some(f) => load.body.moved(f),
    };
    links[5] = links[5].combined(&load_body);
    let gravity_dh0 = match &model.base_from_dh0 {
        None => *gravity_base,
        Some(b) => b.rotation.inverse() * gravity_base,
    };
    let gravity_base = &gravity_dh0;
    let mut w = Vector3::zeros();
    let mut wd = Vector3::zeros();
    // Gravity as an upward acceleration of the base.
    let mut a = -gravity_base;
    let mut g = *gravity_base;
    let mut f_link = [Vector3::zeros(); 6];
    let mut n_link = [Vector3::zeros(); 6];
    for i in 0..6 {
        let rt = rot[i].transpose();
        let wd_new = rt * (wd + z * qdd[i] + w.cross(&(z * qd[i])));
        let w_new = rt * (w + z * qd[i]);
        a = rt * a + wd_new.cross(&p[i]) + w_new.cross(&w_new.cross(&p[i]));
        g = rt * g;
        w = w_new;
        wd = wd_new;
        let l = &links[i];
        let ac = a + wd.cross(&l.com_m) + w.cross(&w.cross(&l.com_m));
        f_link[i] = ac * l.mass_kg;
        n_link[i] = l.inertia_kg_m2 * wd + w.cross(&(l.inertia_kg_m2 * w));
    }
    let mut torque = [0.0; 6];
    let mut f = Vector3::zeros();
    let mut n = Vector3::zeros();
    for i in (0..6).rev() {
        // f, n: what link i+1 needs from link i, in frame i+1; brought into frame i.
        let (f_next, n_next) = if i == 5 {
            (Vector3::zeros(), Vector3::zeros())
        } else {
            (rot[i + 1] * f, rot[i + 1] * n)
        };
        let l = &links[i];
        n = n_next + p[i].cross(&f_next) + (p[i] + l.com_m).cross(&f_link[i]) + n_link[i];
        f = f_next + f_link[i];
        torque[i] = n.dot(&(rot[i].transpose() * z));
    }
    let at_dh6 = InverseDynamics {
        torque_nm: torque,
        flange_omega: w,
        flange_omega_dot: wd,
        flange_accel: a + g,
        gravity_flange: g,
    };
    match &model.dh6_from_flange {
        None => at_dh6,
        Some(f) => {
            let back = f.rotation.inverse();
            InverseDynamics {
                torque_nm: torque,
                flange_omega: back * w,
                flange_omega_dot: back * wd,
                flange_accel: back * at_dh6.point_accel(&f.translation.vector),
                gravity_flange: back * g,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn down() -> Vector3<f64> {
        Vector3::new(0.0, 0.0, -G_M_S2)
    }

    /// Static torques are the gradient of the potential energy: checked by a central
    /// difference of `Σ m·g·z_com` over each joint (an independent route).
    #[test]
    fn static_torques_are_the_gradient_of_potential_energy() {
        for preset in RobotPreset::ALL {
            let m = RobotModel::from_preset(preset);
            let arm = ArmDynamics::of_preset(preset);
            let load = FlangeLoad::cube(2.0, 0.1, Vector3::new(0.01, -0.02, 0.15));
            let q = [0.3, -1.1, 1.4, -0.7, 1.2, 0.4];
            let energy = |q: &Joints| {
                let frames = crate::kinematics::link_frames(&m, q);
                (0..6)
                    .map(|i| {
                        let mut l = arm.links[i];
                        if i == 5 {
                            l = l.combined(&load.body);
                        }
                        let c = frames[i + 1] * crate::math::Point3::from(l.com_m);
                        l.mass_kg * G_M_S2 * c.z
                    })
                    .sum::<f64>()
            };
            let tau = inverse_dynamics(&m, &arm, &load, &q, &[0.0; 6], &[0.0; 6], &down());
            for j in 0..6 {
                let h = 1e-6;
                let mut a = q;
                let mut b = q;
                a[j] += h;
                b[j] -= h;
                let grad = (energy(&a) - energy(&b)) / (2.0 * h);
                assert!(
                    (tau.torque_nm[j] - grad).abs() < 1e-6,
                    "{preset:?} joint {j}: {} vs {grad}",
                    tau.torque_nm[j]
                );
            }
        }
    }

    /// A point mass at the end of a horizontal UR10 arm: the shoulder carries the
    /// arm's and the load's weight times their lever arms (hand-computed).
    #[test]
    fn shoulder_holds_the_stretched_arm_and_a_10_kg_load() {
        let m = RobotModel::ur10();
        let arm = ArmDynamics::of_preset(RobotPreset::Ur10);
        let q = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let none = inverse_dynamics(
            &m,
            &arm,
            &FlangeLoad::none(),
            &q,
            &[0.0; 6],
            &[0.0; 6],
            &down(),
        );
        let load = FlangeLoad::cube(10.0, 0.0, Vector3::zeros());
        let with = inverse_dynamics(&m, &arm, &load, &q, &[0.0; 6], &[0.0; 6], &down());
        // At q = 0 the flange is 1.1843 m out along −x of the base: 10 kg there adds
        // 10·g·1.1843 = 116.1 N·m at the shoulder (sign: the load pulls the arm down).
        let extra = with.torque_nm[1] - none.torque_nm[1];
        assert!(
            (extra.abs() - 10.0 * G_M_S2 * 1.1843).abs() < 1e-9,
            "{extra}"
        );
        // Within the shoulder's 330 N·m rating at rest, with the arm's own weight.
        assert!(with.torque_nm[1].abs() < 330.0, "{}", with.torque_nm[1]);
    }

    #[test]
    fn combining_bodies_keeps_mass_centre_and_parallel_axis_inertia() {
        let a = LinkInertia::point(1.0, [0.0, 0.0, 0.0]);
        let b = LinkInertia::point(3.0, [0.0, 0.0, 1.0]);
        let c = a.combined(&b);
        assert_eq!(c.mass_kg, 4.0);
        assert!((c.com_m.z - 0.75).abs() < 1e-15);
        // About the centre: 1·0.75² + 3·0.25² = 0.75 for x and y, 0 for z.
        assert!((c.inertia_kg_m2[(0, 0)] - 0.75).abs() < 1e-12);
        assert!((c.inertia_kg_m2[(1, 1)] - 0.75).abs() < 1e-12);
        assert!(c.inertia_kg_m2[(2, 2)].abs() < 1e-12);
    }

    #[test]
    fn ratings_follow_the_joint_sizes() {
        let r = |p| ArmDynamics::of_preset(p).rated_torque_nm;
        assert_eq!(
            r(RobotPreset::Ur10),
            [330.0, 330.0, 150.0, 56.0, 56.0, 56.0]
        );
        assert_eq!(r(RobotPreset::Ur5), [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]);
        assert_eq!(r(RobotPreset::Ur3), [56.0, 56.0, 28.0, 12.0, 12.0, 12.0]);
        assert_eq!(
            ArmDynamics::of_preset(RobotPreset::Ur10).rated_payload_kg,
            10.0
        );
        // The link masses are the robot model's.
        for p in RobotPreset::ALL {
            let masses = ArmDynamics::of_preset(p).links.map(|l| l.mass_kg);
            let model = p.link_masses_kg();
            for i in 0..6 {
                assert_eq!(masses[i], model[i], "{p:?} link {i}");
            }
        }
    }
}
