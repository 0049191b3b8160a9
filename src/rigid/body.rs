//! The state of one rigid body and its kinematics (NOTES §4.2).
//!
//! Angular quantities live in 3D for both dimensions: a 2D body rotates about z, its angular
//! velocity is (0, 0, ω), its orientation a unit quaternion about z and its inertia I_zz on the
//! diagonal, so 2D and 3D are the same code. Positions and velocities of D components are lifted
//! to 3D for the cross products ([`lift`], [`lower`]).

use super::shapes::{BodyParticle, MassProperties};
use nalgebra::{Matrix3, SVector, UnitQuaternion, Vector3};

/// How a body moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// Moved by gravity, the fluid and contacts.
    Free,
    /// Never moves (infinite mass in contacts).
    Fixed,
    /// Moves with a prescribed velocity v(t) = v₀ + A ω_p cos(ω_p t) (a constant velocity plus
    /// a sinusoidal translation of amplitude A and angular frequency ω_p), and a constant angular
    /// velocity; infinite mass in contacts.
    Prescribed {
        /// Constant part of the velocity (m/s; 3D components, z unused in 2D).
        velocity: Vector3<f64>,
        /// Amplitude of the sinusoidal translation (m).
        amplitude: Vector3<f64>,
        /// Its angular frequency ω_p (rad/s).
        frequency: f64,
        /// Constant angular velocity (rad/s).
        angular: Vector3<f64>,
    },
}

/// A rigid body: mass properties, state and its particles in the body frame.
#[derive(Debug, Clone)]
pub struct RigidBody<const D: usize> {
    /// Mass M (kg; per metre of depth in 2D).
    pub mass: f64,
    /// Inertia tensor about the centre of mass in the body frame, I₀.
    pub inertia: Matrix3<f64>,
    /// Centre of mass X_G (m).
    pub position: SVector<f64, D>,
    /// Orientation R (unit quaternion; about z in 2D).
    pub orientation: UnitQuaternion<f64>,
    /// Velocity V of the centre of mass (m/s).
    pub velocity: SVector<f64, D>,
    /// Angular velocity Ω (rad/s, world frame; (0, 0, ω) in 2D).
    pub angular_velocity: Vector3<f64>,
    /// How it moves.
    pub motion: Motion,
    /// Index into the contact-law table (its material).
    pub material: u16,
    /// Its particles: offsets from the centre of mass and surface normals, body frame.
    pub particles: Vec<BodyParticle<D>>,
}

/// The 3D vector of a D-vector (zeros in the missing components).
pub fn lift<const D: usize>(v: &SVector<f64, D>) -> Vector3<f64> {
    Vector3::from_fn(|k, _| if k < D { v[k] } else { 0.0 })
}

/// The first D components of a 3D vector.
pub fn lower<const D: usize>(v: &Vector3<f64>) -> SVector<f64, D> {
    SVector::from_fn(|k, _| v[k])
}

impl<const D: usize> RigidBody<D> {
    /// A body at rest with centre of mass at `position`, unrotated.
    pub fn new(
        props: &MassProperties<D>,
        particles: Vec<BodyParticle<D>>,
        position: SVector<f64, D>,
        motion: Motion,
    ) -> Self {
        RigidBody {
            mass: props.mass,
            inertia: props.inertia,
            position,
            orientation: UnitQuaternion::identity(),
            velocity: SVector::zeros(),
            angular_velocity: Vector3::zeros(),
            motion,
            material: 0,
            particles,
        }
    }

    /// The largest distance from its centre of mass to one of its particles (m).
    pub fn particle_radius(&self) -> f64 {
        self.particles
            .iter()
            .map(|p| p.offset.norm())
            .fold(0.0, f64::max)
    }

    /// Whether forces and contacts move it.
    pub fn is_free(&self) -> bool {
        matches!(self.motion, Motion::Free)
    }

    /// 1/M, zero unless free.
    pub fn inverse_mass(&self) -> f64 {
        if self.is_free() { 1.0 / self.mass } else { 0.0 }
    }

    /// The world-frame inverse inertia R I₀⁻¹ Rᵀ, zero unless free.
    pub fn inverse_inertia(&self) -> Matrix3<f64> {
        if !self.is_free() {
            return Matrix3::zeros();
        }
        let r = self.orientation.to_rotation_matrix();
        let inv = self
            .inertia
            .try_inverse()
            .expect("a positive definite inertia tensor");
        r.matrix() * inv * r.matrix().transpose()
    }

    /// The world-frame inertia R I₀ Rᵀ.
    pub fn world_inertia(&self) -> Matrix3<f64> {
        let r = self.orientation.to_rotation_matrix();
        r.matrix() * self.inertia * r.matrix().transpose()
    }

    /// World position of body particle `a`: x_a = X_G + R s_a.
    pub fn particle_position(&self, a: usize) -> SVector<f64, D> {
        self.position + lower(&(self.orientation * lift(&self.particles[a].offset)))
    }

    /// World outward normal of body particle `a`'s nearest surface point: R n_a.
    pub fn particle_normal(&self, a: usize) -> SVector<f64, D> {
        lower(&(self.orientation * lift(&self.particles[a].normal)))
    }

    /// Velocity of the material point at world position `x`: V + Ω × (x − X_G).
    pub fn point_velocity(&self, x: &SVector<f64, D>) -> SVector<f64, D> {
        let r = lift(&(x - self.position));
        self.velocity + lower(&self.angular_velocity.cross(&r))
    }

    /// The prescribed velocity and angular velocity at time `t` (for a prescribed body).
    pub fn prescribed_velocity(&self, t: f64) -> Option<(SVector<f64, D>, Vector3<f64>)> {
        match self.motion {
            Motion::Prescribed {
                velocity,
                amplitude,
                frequency,
                angular,
            } => {
                let v = velocity + amplitude * (frequency * (frequency * t).cos());
                Some((lower(&v), angular))
            }
            _ => None,
        }
    }

    /// Kinetic energy ½ M |V|² + ½ Ωᵀ I Ω.
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.velocity.norm_squared()
            + 0.5
                * self
                    .angular_velocity
                    .dot(&(self.world_inertia() * self.angular_velocity))
    }

    /// The rotation angle about z (2D bodies), in (−π, π].
    pub fn angle(&self) -> f64 {
        let q = self.orientation;
        2.0 * q.k.atan2(q.w)
    }

    /// Moves the body over `dt` with its current velocities: X += Δt V and
    /// q ← exp(½ Δt Ω) q (the exact rotation for Ω constant over the step).
    pub fn advance_position(&mut self, dt: f64) {
        self.position += self.velocity * dt;
        let rot = UnitQuaternion::from_scaled_axis(self.angular_velocity * dt);
        self.orientation = rot * self.orientation;
        if D == 2 {
            // Keep a 2D body's orientation exactly about z against round-off.
            self.orientation = UnitQuaternion::from_euler_angles(0.0, 0.0, self.angle());
        }
    }

    /// Velocity update from a force F and torque T (world frame) and gravity g over `dt`:
    /// V += Δt (F/M + g), Ω += Δt I⁻¹ (T − Ω × IΩ) (Euler's equations; the gyroscopic term is
    /// zero in 2D).
    pub fn apply_forces(
        &mut self,
        force: &SVector<f64, D>,
        torque: &Vector3<f64>,
        gravity: &SVector<f64, D>,
        dt: f64,
    ) {
        if !self.is_free() {
            return;
        }
        self.velocity += (force / self.mass + gravity) * dt;
        let iw = self.world_inertia();
        let gyro = self.angular_velocity.cross(&(iw * self.angular_velocity));
        let mut dw = self.inverse_inertia() * (torque - gyro) * dt;
        if D == 2 {
            dw[0] = 0.0;
            dw[1] = 0.0;
        }
        self.angular_velocity += dw;
    }

    /// Applies impulse `p` at world point `x`: V += P/M, Ω += I⁻¹ (r × P).
    pub fn apply_impulse(&mut self, p: &SVector<f64, D>, x: &SVector<f64, D>) {
        if !self.is_free() {
            return;
        }
        self.velocity += p / self.mass;
        let r = lift(&(x - self.position));
        self.angular_velocity += self.inverse_inertia() * r.cross(&lift(p));
    }
}
