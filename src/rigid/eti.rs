//! The energy-tracking impulse (ETI) method for simultaneous multi-point contacts
//! (NOTES §4.5; after the energy-tracking method of Tang, Paluszny & Zimmerman, CMAME 2014,
//! as used by Li, Asai et al. 2021 for particle-discretised rigid bodies).
//!
//! All contacts receive small normal impulse increments at the same time (Jacobi: every
//! increment is computed from one velocity state, then all are applied). Each contact tracks
//! the work of its normal impulse, W = ∫ u_n dP_n, split into the compression part W_c (while
//! u_n < 0) and the restitution part W_r (u_n > 0); the work of an increment is the trapezoid
//! ΔP (u_n⁻ + u_n⁺)/2 of the normal velocity before and after it, which is exact because u_n is
//! linear in the impulses. A contact leaves compression when u_n reaches 0 and separates once
//! W_r = e² |W_c| — Stronge's energetic coefficient of restitution (Stronge 1990, Proc. R. Soc.
//! A 431, 169), which keeps e exact however many points touch at once. Coulomb friction acts
//! with every increment: ΔP_t = −min(μ ΔP_n, |u_t| / (n_c t·K·t)) t, the stick limit shared
//! among the n_c contacts of the same body pair so that Jacobi increments do not overshoot.

use nalgebra::{Matrix3, Vector3};

/// A body's velocity state as the contact solver sees it (3D quantities; 2D bodies have
/// z = 0 and rotate about z).
#[derive(Debug, Clone, Copy)]
pub struct ContactBody {
    /// 1/M (0 for fixed or prescribed bodies).
    pub inverse_mass: f64,
    /// World-frame inverse inertia (0 for fixed or prescribed bodies).
    pub inverse_inertia: Matrix3<f64>,
    /// Centre of mass.
    pub position: Vector3<f64>,
    /// Velocity of the centre of mass.
    pub velocity: Vector3<f64>,
    /// Angular velocity.
    pub angular_velocity: Vector3<f64>,
}

impl ContactBody {
    fn point_velocity(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.velocity + self.angular_velocity.cross(&(x - self.position))
    }

    /// t·K_self·t: the velocity change along t at x per unit impulse along t at x.
    fn compliance(&self, x: &Vector3<f64>, t: &Vector3<f64>) -> f64 {
        let r = x - self.position;
        let rt = r.cross(t);
        self.inverse_mass + rt.dot(&(self.inverse_inertia * rt))
    }
}

/// One contact point between body `a` (or a fixed wall when `None`) and body `b`.
#[derive(Debug, Clone, Copy)]
pub struct Contact {
    /// The first body; `None` for a wall.
    pub a: Option<usize>,
    /// The second body.
    pub b: usize,
    /// The contact point (world).
    pub point: Vector3<f64>,
    /// Unit normal from a to b (the impulse on b is +P n).
    pub normal: Vector3<f64>,
    /// Stronge's energetic coefficient of restitution e.
    pub restitution: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
}

/// Settings of the ETI solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EtiOptions {
    /// Number of increments N in which the largest contact's compression impulse is applied
    /// (ΔP_ref = max_k(−u_n,k/κ_n,k)/N; NOTES §4.5 suggests 100–1000).
    pub increments: usize,
    /// Approach speeds below this are resting contact: restitution 0 (m/s). A body resting under
    /// gravity approaches at |g|Δt every step; bouncing that back would make it chatter.
    pub resting_speed: f64,
    /// Largest number of sweeps before giving up.
    pub max_sweeps: usize,
}

impl Default for EtiOptions {
    fn default() -> Self {
        EtiOptions {
            increments: 400,
            resting_speed: 0.0,
            max_sweeps: 200_000,
        }
    }
}

/// What the solver did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EtiReport {
    /// Jacobi sweeps.
    pub sweeps: usize,
    /// Contacts that were active (approaching at some point).
    pub active: usize,
    /// Whether every contact ended separated or at rest.
    pub converged: bool,
    /// Total normal impulse applied (sum over contacts).
    pub normal_impulse: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Idle,
    Compression,
    Restitution,
    Separated,
}

/// Resolves the contacts by ETI, changing the bodies' velocities in place; returns the normal
/// impulse of each contact with the report.
pub fn resolve(
    bodies: &mut [ContactBody],
    contacts: &[Contact],
    options: &EtiOptions,
) -> (Vec<f64>, EtiReport) {
    let nc = contacts.len();
    let mut impulse = vec![0.0; nc];
    if nc == 0 {
        return (
            impulse,
            EtiReport {
                converged: true,
                ..Default::default()
            },
        );
    }
    const APPROACH_TOL: f64 = 1e-12;
    let rel = |bodies: &[ContactBody], c: &Contact| -> Vector3<f64> {
        let vb = bodies[c.b].point_velocity(&c.point);
        let va =
            c.a.map(|a| bodies[a].point_velocity(&c.point))
                .unwrap_or_else(Vector3::zeros);
        vb - va
    };
    let compliance = |bodies: &[ContactBody], c: &Contact, t: &Vector3<f64>| -> f64 {
        bodies[c.b].compliance(&c.point, t)
            + c.a
                .map(|a| bodies[a].compliance(&c.point, t))
                .unwrap_or(0.0)
    };
    // Contacts per body pair, for sharing the stick limit and the compression cap.
    let pair_count: Vec<f64> = contacts
        .iter()
        .map(|c| contacts.iter().filter(|d| d.a == c.a && d.b == c.b).count() as f64)
        .collect();
    let kappa: Vec<f64> = contacts
        .iter()
        .map(|c| compliance(bodies, c, &c.normal))
        .collect();
    let mut phase = vec![Phase::Idle; nc];
    let mut e2 = vec![0.0; nc];
    let mut wc = vec![0.0; nc];
    let mut wr = vec![0.0; nc];
    let mut p_ref: f64 = 0.0;
    for (k, c) in contacts.iter().enumerate() {
        let un = rel(bodies, c).dot(&c.normal);
        if un < -APPROACH_TOL && kappa[k] > 0.0 {
            phase[k] = Phase::Compression;
            let e = if -un < options.resting_speed {
                0.0
            } else {
                c.restitution
            };
            e2[k] = e * e;
            p_ref = p_ref.max(-un / kappa[k]);
        }
    }
    let mut report = EtiReport::default();
    if p_ref == 0.0 {
        report.converged = true;
        return (impulse, report);
    }
    let dp_ref = p_ref / options.increments.max(1) as f64;
    // A contact whose approach speed has fallen below this is at rest (the Jacobi increments
    // reach u_n = 0 geometrically, never exactly).
    let v_ref = contacts
        .iter()
        .map(|c| -rel(bodies, c).dot(&c.normal))
        .fold(0.0, f64::max);
    let u_tol = APPROACH_TOL.max(1e-6 * v_ref);
    let mut active = vec![false; nc];
    let mut dp_n = vec![0.0; nc];
    let mut dp_t = vec![Vector3::zeros(); nc];
    let mut un_pre = vec![0.0; nc];
    let mut p_t = vec![Vector3::zeros(); nc];
    let mut stalled = false;
    while report.sweeps < options.max_sweeps {
        // Increments from one velocity state.
        let mut any = false;
        for (k, c) in contacts.iter().enumerate() {
            dp_n[k] = 0.0;
            dp_t[k] = Vector3::zeros();
            if kappa[k] <= 0.0 {
                continue;
            }
            let u = rel(bodies, c);
            let un = u.dot(&c.normal);
            un_pre[k] = un;
            if matches!(phase[k], Phase::Idle | Phase::Separated) && un < -u_tol {
                // Re-compression caused by the other contacts.
                if phase[k] == Phase::Idle {
                    e2[k] = c.restitution * c.restitution;
                }
                phase[k] = Phase::Compression;
            }
            let d = match phase[k] {
                Phase::Compression => {
                    if un >= -u_tol {
                        phase[k] = Phase::Restitution;
                        0.0
                    } else {
                        dp_ref.min(-un / (kappa[k] * pair_count[k]))
                    }
                }
                Phase::Restitution => {
                    let remaining = e2[k] * -wc[k] - wr[k];
                    if remaining <= 1e-12 * -wc[k] {
                        phase[k] = Phase::Separated;
                        0.0
                    } else {
                        // The increment whose own work ΔP(u_n + ½κΔP) equals what is left.
                        let kn = kappa[k];
                        // (rationalised: no cancellation when u_n > 0)
                        let root = (un * un + 2.0 * kn * remaining).max(0.0).sqrt();
                        let dmax = if un > 0.0 {
                            2.0 * remaining / (un + root)
                        } else {
                            (root - un) / kn
                        };
                        dp_ref.min(dmax / pair_count[k])
                    }
                }
                _ => 0.0,
            };
            if d > 0.0 {
                any = true;
                active[k] = true;
                dp_n[k] = d;
            }
            if c.friction > 0.0 && d > 0.0 {
                let ut = u - c.normal * un;
                let speed = ut.norm();
                if speed > u_tol {
                    let t = ut / speed;
                    let kt = compliance(bodies, c, &t) * pair_count[k];
                    dp_t[k] = -t * (c.friction * d).min(speed / kt);
                }
            }
        }
        if !any {
            if phase
                .iter()
                .all(|p| matches!(p, Phase::Idle | Phase::Separated))
            {
                report.converged = true;
                break;
            }
            // Phases changed in this sweep without an increment: sweep again, once; a second
            // sweep without increments ends what is left (nothing can change any more).
            report.sweeps += 1;
            if stalled {
                for p in phase.iter_mut() {
                    *p = Phase::Separated;
                }
                report.converged = true;
                break;
            }
            stalled = true;
            continue;
        }
        report.sweeps += 1;
        stalled = false;
        // Apply all increments.
        for (k, c) in contacts.iter().enumerate() {
            if dp_n[k] == 0.0 && dp_t[k] == Vector3::zeros() {
                continue;
            }
            let p = c.normal * dp_n[k] + dp_t[k];
            apply(&mut bodies[c.b], &p, &c.point);
            if let Some(a) = c.a {
                apply(&mut bodies[a], &(-p), &c.point);
            }
        }
        // Work of each increment by the trapezoid of u_n before and after it.
        for (k, c) in contacts.iter().enumerate() {
            if dp_n[k] == 0.0 {
                continue;
            }
            impulse[k] += dp_n[k];
            p_t[k] += dp_t[k];
            let (u0, u1, d) = (un_pre[k], rel(bodies, c).dot(&c.normal), dp_n[k]);
            if u0 <= 0.0 && u1 <= 0.0 {
                wc[k] += 0.5 * d * (u0 + u1);
            } else if u0 >= 0.0 && u1 >= 0.0 {
                wr[k] += 0.5 * d * (u0 + u1);
            } else {
                // u_n crosses zero inside the increment at the fraction s of ΔP.
                let s = u0 / (u0 - u1);
                let (neg, pos) = if u0 < 0.0 { (u0, u1) } else { (u1, u0) };
                let (s_neg, s_pos) = if u0 < 0.0 { (s, 1.0 - s) } else { (1.0 - s, s) };
                wc[k] += 0.5 * d * s_neg * neg;
                wr[k] += 0.5 * d * s_pos * pos;
            }
            if phase[k] == Phase::Compression && u1 >= -u_tol {
                phase[k] = Phase::Restitution;
            }
            if phase[k] == Phase::Restitution && wr[k] >= e2[k] * -wc[k] {
                phase[k] = Phase::Separated;
            }
        }
    }
    // Plastic (e = 0) contacts — resting ones among them — end at u_n = 0 and, inside the
    // friction cone, u_t = 0: the gradual increments only ever push, so a contact loaded early
    // and lifted later by the others (a block on a slope tipped by its own friction) would keep
    // a separating velocity; its accumulated impulse may give back down to zero (projected
    // Jacobi on the accumulated impulses, as for an LCP). No energy is tracked for e = 0.
    let plastic: Vec<usize> = (0..nc)
        .filter(|&k| e2[k] == 0.0 && impulse[k] > 0.0 && kappa[k] > 0.0)
        .collect();
    if report.converged && !plastic.is_empty() {
        let scale = plastic.iter().map(|&k| impulse[k]).fold(0.0, f64::max);
        for _ in 0..options.max_sweeps.min(20_000) {
            let mut change: f64 = 0.0;
            let mut incr = Vec::with_capacity(plastic.len());
            for &k in &plastic {
                let c = &contacts[k];
                let u = rel(bodies, c);
                let un = u.dot(&c.normal);
                let pn = (impulse[k] - un / (kappa[k] * pair_count[k])).max(0.0);
                let mut pt = p_t[k];
                let ut = u - c.normal * un;
                let speed = ut.norm();
                if c.friction > 0.0 && speed > 0.0 {
                    let t = ut / speed;
                    pt -= t * (speed / (compliance(bodies, c, &t) * pair_count[k]));
                }
                let cap = c.friction * pn;
                if pt.norm() > cap {
                    pt *= cap / pt.norm();
                }
                change = change
                    .max((pn - impulse[k]).abs())
                    .max((pt - p_t[k]).norm());
                incr.push((k, pn - impulse[k], pt - p_t[k], pn, pt));
            }
            for &(k, dn, dt, pn, pt) in &incr {
                let c = &contacts[k];
                let p = c.normal * dn + dt;
                apply(&mut bodies[c.b], &p, &c.point);
                if let Some(a) = c.a {
                    apply(&mut bodies[a], &(-p), &c.point);
                }
                impulse[k] = pn;
                p_t[k] = pt;
            }
            report.sweeps += 1;
            if change <= 1e-9 * scale {
                break;
            }
        }
    }
    report.active = active.iter().filter(|&&a| a).count();
    report.normal_impulse = impulse.iter().sum();
    (impulse, report)
}

fn apply(b: &mut ContactBody, p: &Vector3<f64>, x: &Vector3<f64>) {
    if b.inverse_mass == 0.0 {
        return;
    }
    b.velocity += p * b.inverse_mass;
    b.angular_velocity += b.inverse_inertia * (x - b.position).cross(p);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(m: f64, i: f64, x: Vector3<f64>, v: Vector3<f64>) -> ContactBody {
        ContactBody {
            inverse_mass: 1.0 / m,
            inverse_inertia: Matrix3::identity() / i,
            position: x,
            velocity: v,
            angular_velocity: Vector3::zeros(),
        }
    }

    fn ke(b: &ContactBody, i: f64) -> f64 {
        0.5 * b.velocity.norm_squared() / b.inverse_mass
            + 0.5 * i * b.angular_velocity.norm_squared()
    }

    fn wall_contact(b: usize, x: f64, e: f64, mu: f64) -> Contact {
        Contact {
            a: None,
            b,
            point: Vector3::new(x, 0.0, 0.0),
            normal: Vector3::new(0.0, 1.0, 0.0),
            restitution: e,
            friction: mu,
        }
    }

    #[test]
    fn single_central_contact_rebounds_at_e_times_the_approach_speed() {
        let mut b = [body(
            1.0,
            0.5,
            Vector3::new(0.0, 0.5, 0.0),
            Vector3::new(0.0, -2.0, 0.0),
        )];
        let (_, r) = resolve(
            &mut b,
            &[wall_contact(0, 0.0, 0.6, 0.0)],
            &EtiOptions::default(),
        );
        assert!(r.converged);
        assert!(
            (b[0].velocity[1] - 1.2).abs() < 1e-9,
            "{}",
            b[0].velocity[1]
        );
    }

    #[test]
    fn flat_bar_on_two_points_keeps_its_energy_and_does_not_spin() {
        let i = 4.0 / 12.0;
        let mut b = [body(1.0, i, Vector3::zeros(), Vector3::new(0.0, -1.0, 0.0))];
        let k0 = ke(&b[0], i);
        let cs = [
            wall_contact(0, -1.0, 1.0, 0.0),
            wall_contact(0, 1.0, 1.0, 0.0),
        ];
        let (_, r) = resolve(&mut b, &cs, &EtiOptions::default());
        assert!(r.converged);
        assert!((ke(&b[0], i) / k0 - 1.0).abs() < 1e-6);
        assert!(b[0].angular_velocity.norm() < 1e-12);
        assert!((b[0].velocity[1] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn newtons_cradle_conserves_momentum_and_energy() {
        let mut b = [
            body(
                1.0,
                1.0,
                Vector3::new(0.0, 0.0, 0.0),
                Vector3::new(1.0, 0.0, 0.0),
            ),
            body(1.0, 1.0, Vector3::new(2.0, 0.0, 0.0), Vector3::zeros()),
            body(1.0, 1.0, Vector3::new(4.0, 0.0, 0.0), Vector3::zeros()),
        ];
        let c = |a, bb, x| Contact {
            a: Some(a),
            b: bb,
            point: Vector3::new(x, 0.0, 0.0),
            normal: Vector3::new(1.0, 0.0, 0.0),
            restitution: 1.0,
            friction: 0.0,
        };
        let (_, r) = resolve(
            &mut b,
            &[c(0, 1, 1.0), c(1, 2, 3.0)],
            &EtiOptions::default(),
        );
        assert!(r.converged);
        let p: f64 = b.iter().map(|b| b.velocity[0]).sum();
        let k: f64 = b.iter().map(|b| 0.5 * b.velocity.norm_squared()).sum();
        assert!((p - 1.0).abs() < 1e-9);
        assert!((k - 0.5).abs() < 1e-3, "kinetic energy {k}");
    }

    #[test]
    fn friction_never_reverses_the_sliding_direction() {
        let mut b = [body(
            1.0,
            1.0 / 6.0,
            Vector3::new(0.0, 0.5, 0.0),
            Vector3::new(0.1, -1.0, 0.0),
        )];
        let cs = [
            wall_contact(0, -0.5, 0.0, 0.8),
            wall_contact(0, 0.5, 0.0, 0.8),
        ];
        resolve(&mut b, &cs, &EtiOptions::default());
        // At both corners: no slip reversed (u_t ≥ 0) and no approach left (u_n ≥ 0), to the
        // solver's at-rest tolerance 10⁻⁶ of the approach speed.
        for x in [-0.5, 0.5] {
            let v = b[0].point_velocity(&Vector3::new(x, 0.0, 0.0));
            assert!(v[0] > -1e-6 && v[1] > -1e-6, "corner {x}: {v:?}");
        }
        // The friction impulse cannot exceed μ times the normal impulse: |Δv_x| ≤ μ |Δv_y|.
        let (dvx, dvy) = (b[0].velocity[0] - 0.1, b[0].velocity[1] + 1.0);
        assert!(dvx.abs() <= 0.8 * dvy.abs() + 1e-9);
    }
}
