//! Inflow and outflow buffers of the ISPH solver (NOTES §6.2; the channel geometry and the
//! inflow profile are [`OpenChannel`]'s): after each step the buffer particles are moved, inlet
//! buffer particles that crossed the inlet plane become fluid (and a new buffer particle is
//! created a buffer depth upstream of each), fluid particles that crossed the outlet plane join
//! the outlet buffer, and outlet particles past its end are deleted.
//!
//! In the step, buffer particles are wall particles (not integrated by the projection):
//! - inlet: velocity the prescribed inflow U(x); normal along the flow, so their PPE rows carry
//!   the fluid pressure upstream with the projection's Neumann condition
//!   (ρ₀/Δt)((u*_f − U)·n)((x_w − x_f)·n), as at a moving wall (Tafuni et al. 2018 extrapolate
//!   the pressure into the inlet buffer likewise);
//! - outlet: the velocity each had when it left the fluid (a zero-gradient outflow, Lastiwka et
//!   al. 2009), p = 0 (a Dirichlet row);
//! - both: their own velocity in the viscous term and in ∇·u* (not the no-slip mirror of a wall),
//!   and they move in the predicted density ρ*.

use super::Isph;
use crate::boundary::{OpenChannel, Zone};
use crate::scene::ParticleKind;
use crate::{Error, Result};
use nalgebra::SVector;

/// A particle's role with respect to the open boundaries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) enum Buffer {
    /// Not a buffer particle (fluid, or a wall).
    #[default]
    None,
    /// In the inlet buffer: moves with the prescribed inflow.
    Inlet,
    /// In the outlet buffer: moves with its frozen velocity, p = 0.
    Outlet,
}

/// The open boundaries of a solver and what they have done.
#[derive(Debug, Clone)]
pub(crate) struct OpenBoundaries {
    pub channel: OpenChannel,
    /// Reference density of the α term for fluid particles made at the inlet: the median
    /// reference density of the fluid inside the channel at the start (a full lattice support).
    pub reference: f64,
    /// The next particle id to give a new inlet particle.
    pub next_id: u64,
    /// Particles created at the inlet so far.
    pub created: usize,
    /// Particles deleted past the outlet buffer (or upstream of the inlet buffer) so far.
    pub deleted: usize,
}

/// What the open boundaries did in the solver's life so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OpenFlowCounts {
    /// Fluid particles in the channel (between the planes) now.
    pub fluid: usize,
    /// Particles in the inlet buffer now.
    pub inlet: usize,
    /// Particles in the outlet buffer now.
    pub outlet: usize,
    /// Particles created at the inlet so far.
    pub created: usize,
    /// Particles deleted at the end of the outlet buffer so far.
    pub deleted: usize,
}

impl<const D: usize> Isph<D> {
    /// Opens the channel `channel`: the fluid particles in its inlet buffer become inlet
    /// particles moving with the inflow profile, those in its outlet buffer outlet particles
    /// (p = 0, their velocity frozen), and those beyond either buffer are removed. Walls are
    /// left as they are (lateral walls should run through both buffers). Only before the first
    /// step. Open boundaries are not part of [`Isph::state`]: a checkpoint does not restore them.
    pub fn set_open_channel(&mut self, channel: OpenChannel) -> Result<()> {
        if self.steps > 0 {
            return Err(Error::invalid(
                format!("open channel set after {} steps", self.steps),
                "open boundaries set before the first step",
            ));
        }
        channel
            .check(D, self.kernel.support_radius())
            .map_err(|e| Error::invalid(format!("open channel: {e}"), "a valid open channel"))?;
        let n = self.particles.len();
        let p = &self.particles;
        let mut inside: Vec<f64> = (0..n)
            .filter(|&i| {
                p.kind[i] == ParticleKind::Fluid && channel.zone(&p.position[i]) == Zone::Inside
            })
            .map(|i| self.reference_density[i])
            .collect();
        if inside.is_empty() {
            return Err(Error::invalid(
                "open channel with no fluid particle between its inlet and outlet".to_string(),
                "fluid inside the channel",
            ));
        }
        inside.sort_by(f64::total_cmp);
        let reference = inside[inside.len() / 2];
        let keep: Vec<bool> = (0..n)
            .map(|i| {
                p.kind[i] != ParticleKind::Fluid || channel.zone(&p.position[i]) != Zone::Beyond
            })
            .collect();
        let next_id = p.id.iter().max().map_or(0, |m| m + 1);
        if keep.iter().any(|k| !k) {
            self.remove_particles(&keep)?;
        }
        let direction = channel.direction::<D>();
        for i in 0..self.particles.len() {
            if self.particles.kind[i] != ParticleKind::Fluid {
                continue;
            }
            match channel.zone(&self.particles.position[i]) {
                Zone::InletBuffer => {
                    self.make_inlet(i, &channel, direction);
                    self.reference_density[i] = reference;
                }
                Zone::OutletBuffer => self.make_outlet(i),
                Zone::Inside | Zone::Beyond => {}
            }
        }
        self.open = Some(OpenBoundaries {
            channel,
            reference,
            next_id,
            created: 0,
            deleted: 0,
        });
        Ok(())
    }

    /// The open boundaries' particle counts (`None` without open boundaries).
    pub fn open_flow_counts(&self) -> Option<OpenFlowCounts> {
        let open = self.open.as_ref()?;
        let count = |b: Buffer| self.buffer.iter().filter(|&&x| x == b).count();
        let fluid = (0..self.particles.len())
            .filter(|&i| self.particles.kind[i] == ParticleKind::Fluid)
            .count();
        Some(OpenFlowCounts {
            fluid,
            inlet: count(Buffer::Inlet),
            outlet: count(Buffer::Outlet),
            created: open.created,
            deleted: open.deleted,
        })
    }

    fn make_inlet(&mut self, i: usize, channel: &OpenChannel, direction: SVector<f64, D>) {
        let x = self.particles.position[i];
        self.particles.kind[i] = ParticleKind::Wall;
        self.particles.velocity[i] = channel.inflow_velocity(&x);
        self.wall_normal[i] = direction;
        self.wall_distance[i] = 0.0;
        self.buffer[i] = Buffer::Inlet;
    }

    fn make_outlet(&mut self, i: usize) {
        self.particles.kind[i] = ParticleKind::Wall;
        self.particles.pressure[i] = 0.0;
        self.wall_normal[i] = SVector::zeros();
        self.wall_distance[i] = 0.0;
        self.buffer[i] = Buffer::Outlet;
    }

    /// After a step of `dt`: moves the buffer particles with their velocities, turns inlet
    /// particles past the inlet plane into fluid (creating their replacements upstream), fluid
    /// past the outlet plane into outlet particles, and deletes what has left both buffers.
    pub(super) fn advance_open_boundaries(&mut self, dt: f64) -> Result<()> {
        let Some(mut open) = self.open.take() else {
            return Ok(());
        };
        let channel = open.channel;
        let direction = channel.direction::<D>();
        let depth = channel.buffer_depth();
        let n = self.particles.len();
        for i in 0..n {
            if self.buffer[i] != Buffer::None {
                let u = self.particles.velocity[i];
                self.particles.position[i] += u * dt;
            }
        }
        // Across a periodic axis (a channel periodic across the stream), every particle back
        // into the period before the removals below rebuild the neighbour graph.
        self.search.wrap_positions(&mut self.particles.position);
        for i in 0..n {
            let zone = channel.zone(&self.particles.position[i]);
            match (self.buffer[i], self.particles.kind[i], zone) {
                (Buffer::Inlet, _, Zone::Inside | Zone::OutletBuffer) => {
                    // Into the fluid; its replacement a buffer depth upstream, same lattice row.
                    let x = self.particles.position[i];
                    self.particles.kind[i] = ParticleKind::Fluid;
                    self.wall_normal[i] = SVector::zeros();
                    self.buffer[i] = Buffer::None;
                    self.reference_density[i] = open.reference;
                    let y = x - direction * depth;
                    let k = self.push_particle(i, y);
                    self.particles.id[k] = open.next_id;
                    open.next_id += 1;
                    self.make_inlet(k, &channel, direction);
                    self.reference_density[k] = open.reference;
                    open.created += 1;
                }
                (Buffer::None, ParticleKind::Fluid, Zone::OutletBuffer) => self.make_outlet(i),
                _ => {}
            }
        }
        let keep: Vec<bool> = (0..self.particles.len())
            .map(|i| {
                let movable =
                    self.buffer[i] != Buffer::None || self.particles.kind[i] == ParticleKind::Fluid;
                !(movable && channel.zone(&self.particles.position[i]) == Zone::Beyond)
            })
            .collect();
        let gone = keep.iter().filter(|k| !**k).count();
        if gone > 0 {
            self.remove_particles(&keep)?;
            open.deleted += gone;
        }
        self.open = Some(open);
        Ok(())
    }

    /// Appends a copy of particle `i` (mass, volume, material, kind) at `x`, with every
    /// per-particle array of the solver extended; returns its index.
    fn push_particle(&mut self, i: usize, x: SVector<f64, D>) -> usize {
        let p = &mut self.particles;
        let k = p.push(x, p.kind[i], p.volume[i], p.density[i]);
        p.mass[k] = p.mass[i];
        p.material[k] = p.material[i];
        p.velocity[k] = p.velocity[i];
        p.pressure[k] = p.pressure[i];
        self.wall_normal.push(self.wall_normal[i]);
        self.reference_density.push(self.reference_density[i]);
        self.surface.push(false);
        self.band.push(false);
        self.wall_distance.push(0.0);
        self.body_force.push(SVector::zeros());
        self.buffer.push(Buffer::None);
        self.viscosity.push(self.viscosity[i]);
        self.last_pressure_gradient.push(SVector::zeros());
        k
    }
}
