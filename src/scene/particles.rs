//! The particle set as a structure of arrays, generic over the dimension D.

use nalgebra::SVector;

/// What a particle represents, which decides the physics applied to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[repr(u8)]
pub enum ParticleKind {
    /// A fluid particle, moved by the flow solver.
    #[default]
    Fluid = 0,
    /// A wall (dummy) particle: fixed, or moving with a prescribed velocity.
    Wall = 1,
    /// A particle of a rigid body.
    Rigid = 2,
    /// A particle of a deformable solid.
    Solid = 3,
}

/// Particles as a structure of arrays: entry `i` of every field belongs to particle `i`.
///
/// Fields are public so that physics steps can borrow several of them at once (one mutably,
/// others shared) inside a parallel loop; [`Particles::push`] keeps their lengths equal.
#[derive(Debug, Clone, Default)]
pub struct Particles<const D: usize> {
    /// Position x_i (m).
    pub position: Vec<SVector<f64, D>>,
    /// Velocity u_i (m/s).
    pub velocity: Vec<SVector<f64, D>>,
    /// Pressure p_i (Pa).
    pub pressure: Vec<f64>,
    /// Density ρ_i (kg/m³).
    pub density: Vec<f64>,
    /// Volume V_i (m³ in 3D, m² in 2D).
    pub volume: Vec<f64>,
    /// Mass m_i (kg; per metre of depth in 2D).
    pub mass: Vec<f64>,
    /// What the particle represents.
    pub kind: Vec<ParticleKind>,
    /// Index into the scene's material table.
    pub material: Vec<u16>,
    /// Rigid-body or solid-body index, `u32::MAX` for none.
    pub body: Vec<u32>,
    /// A stable identifier that survives re-sorting.
    pub id: Vec<u64>,
}

/// Keeps the entries `v[i]` with `keep[i]` true, in their order (`keep` has one flag per entry).
pub fn retain_flagged<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut k = keep.iter();
    v.retain(|_| *k.next().expect("one flag per entry"));
}

/// The body index of a particle that belongs to no body.
pub const NO_BODY: u32 = u32::MAX;

impl<const D: usize> Particles<D> {
    /// An empty set.
    pub fn new() -> Self {
        Particles {
            position: Vec::new(),
            velocity: Vec::new(),
            pressure: Vec::new(),
            density: Vec::new(),
            volume: Vec::new(),
            mass: Vec::new(),
            kind: Vec::new(),
            material: Vec::new(),
            body: Vec::new(),
            id: Vec::new(),
        }
    }

    /// Particles of one kind at `positions`, at rest, each with volume `volume` and density
    /// `density` (so mass = density · volume).
    pub fn from_positions(
        positions: Vec<SVector<f64, D>>,
        kind: ParticleKind,
        volume: f64,
        density: f64,
    ) -> Self {
        let mut p = Particles::new();
        for x in positions {
            p.push(x, kind, volume, density);
        }
        p
    }

    /// Appends one particle at rest and returns its index.
    pub fn push(
        &mut self,
        position: SVector<f64, D>,
        kind: ParticleKind,
        volume: f64,
        density: f64,
    ) -> usize {
        let i = self.position.len();
        self.position.push(position);
        self.velocity.push(SVector::zeros());
        self.pressure.push(0.0);
        self.density.push(density);
        self.volume.push(volume);
        self.mass.push(density * volume);
        self.kind.push(kind);
        self.material.push(0);
        self.body.push(NO_BODY);
        self.id.push(i as u64);
        i
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Whether the set has no particles.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Keeps the particles with `keep[i]` true, in their order, and drops the others (every
    /// field alike; ids are kept, so they stay stable).
    pub fn retain(&mut self, keep: &[bool]) {
        assert_eq!(keep.len(), self.len(), "one keep flag per particle");
        retain_flagged(&mut self.position, keep);
        retain_flagged(&mut self.velocity, keep);
        retain_flagged(&mut self.pressure, keep);
        retain_flagged(&mut self.density, keep);
        retain_flagged(&mut self.volume, keep);
        retain_flagged(&mut self.mass, keep);
        retain_flagged(&mut self.kind, keep);
        retain_flagged(&mut self.material, keep);
        retain_flagged(&mut self.body, keep);
        retain_flagged(&mut self.id, keep);
    }

    /// The fluid particle with the largest |u| (the last of equals); `None` without fluid.
    pub fn fastest_fluid(&self) -> Option<usize> {
        (0..self.len())
            .filter(|&i| self.kind[i] == ParticleKind::Fluid)
            .max_by(|&a, &b| self.velocity[a].norm().total_cmp(&self.velocity[b].norm()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn push_keeps_every_field_the_same_length_and_mass_is_density_times_volume() {
        let mut p = Particles::<3>::new();
        p.push(
            SVector::from([0.0, 1.0, 2.0]),
            ParticleKind::Wall,
            1e-3,
            1000.0,
        );
        p.push(
            SVector::from([1.0, 1.0, 2.0]),
            ParticleKind::Fluid,
            2e-3,
            1000.0,
        );
        assert_eq!(p.len(), 2);
        for n in [
            p.velocity.len(),
            p.pressure.len(),
            p.density.len(),
            p.volume.len(),
            p.mass.len(),
            p.kind.len(),
            p.material.len(),
            p.body.len(),
            p.id.len(),
        ] {
            assert_eq!(n, 2);
        }
        assert!((p.mass[1] - 2.0).abs() < 1e-12);
        assert_eq!(p.id, vec![0, 1]);
    }

    #[test]
    fn retain_drops_the_same_entry_of_every_field_and_keeps_ids() {
        let mut p = Particles::<2>::new();
        for k in 0..4 {
            p.push(
                SVector::from([k as f64, 0.0]),
                ParticleKind::Fluid,
                1.0,
                1.0,
            );
            p.pressure[k] = 10.0 * k as f64;
        }
        p.retain(&[true, false, true, false]);
        assert_eq!(p.len(), 2);
        assert_eq!(p.id, vec![0, 2]);
        assert_eq!(p.pressure, vec![0.0, 20.0]);
        assert_eq!(p.position[1][0], 2.0);
        assert_eq!(p.body.len(), 2);
    }
}
