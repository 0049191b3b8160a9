//! `bodies.csv`: the state of every rigid body after every step of a run with `[[bodies]]` —
//! time, step, body index and name, centre of mass, orientation (the angle about z in 2D, in
//! (−π, π], counter-clockwise positive; the unit quaternion w, x, y, z in 3D), velocity, angular velocity, the fluid force and torque
//! of the step (about the centre of mass) and the contact impulse of the step, linear and
//! angular (about the centre of mass, world axes).

use super::series::format_value;
use crate::rigid::RigidSystem;
use crate::{Error, Result};
use nalgebra::{SVector, Vector3};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The column names of `bodies.csv` in dimension `dim` (2 or 3).
pub fn body_columns(dim: usize) -> Vec<String> {
    let axes = &["x", "y", "z"][..dim];
    let mut c: Vec<String> = ["time", "step", "body", "name"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    c.extend(axes.iter().map(|a| a.to_string()));
    if dim == 2 {
        c.push("angle".into());
    } else {
        c.extend(["qw", "qx", "qy", "qz"].iter().map(|s| s.to_string()));
    }
    c.extend(axes.iter().map(|a| format!("v{a}")));
    if dim == 2 {
        c.push("omega".into());
    } else {
        c.extend(axes.iter().map(|a| format!("omega_{a}")));
    }
    c.extend(axes.iter().map(|a| format!("f{a}")));
    if dim == 2 {
        c.push("torque".into());
    } else {
        c.extend(axes.iter().map(|a| format!("torque_{a}")));
    }
    c.extend(axes.iter().map(|a| format!("j{a}")));
    if dim == 2 {
        c.push("angular_j".into());
    } else {
        c.extend(axes.iter().map(|a| format!("angular_j_{a}")));
    }
    c
}

/// `bodies.csv` being written: one row per body per step.
#[derive(Debug)]
pub struct BodiesWriter {
    path: PathBuf,
    out: BufWriter<std::fs::File>,
    names: Vec<String>,
}

impl BodiesWriter {
    fn io(&self) -> impl Fn(std::io::Error) -> Error + '_ {
        move |source| Error::Io {
            path: self.path.clone(),
            source,
        }
    }

    /// Starts `path` with the header of dimension `dim`, for bodies named `names` (names
    /// without commas or quotes: they are written as they are).
    pub fn create(path: &Path, dim: usize, names: Vec<String>) -> Result<Self> {
        let f = std::fs::File::create(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut w = BodiesWriter {
            path: path.to_path_buf(),
            out: BufWriter::new(f),
            names,
        };
        let header = body_columns(dim).join(",");
        writeln!(w.out, "{header}").map_err(w.io())?;
        Ok(w)
    }

    /// Appends one row per body of `system` at `time` and `step`: `forces` the fluid force and
    /// torque on each body over the step, `impulses` its contact impulses over the step, linear
    /// and angular ([`crate::rigid::RigidReport::impulse`] and `angular_impulse`; zero for the
    /// initial state).
    pub fn rows<const D: usize>(
        &mut self,
        time: f64,
        step: usize,
        system: &RigidSystem<D>,
        forces: &[(SVector<f64, D>, Vector3<f64>)],
        impulses: (&[Vector3<f64>], &[Vector3<f64>]),
    ) -> Result<()> {
        for (k, b) in system.bodies.iter().enumerate() {
            let mut numbers = Vec::with_capacity(4 * D + 9);
            numbers.extend(b.position.iter());
            if D == 2 {
                // The rotation about z, wrapped to (−π, π].
                let a = b.angle();
                numbers.push(a.sin().atan2(a.cos()));
            } else {
                let q = b.orientation;
                numbers.extend([q.w, q.i, q.j, q.k]);
            }
            numbers.extend(b.velocity.iter());
            if D == 2 {
                numbers.push(b.angular_velocity[2]);
            } else {
                numbers.extend(b.angular_velocity.iter());
            }
            let (f, t) = forces
                .get(k)
                .copied()
                .unwrap_or((SVector::zeros(), Vector3::zeros()));
            numbers.extend(f.iter());
            if D == 2 {
                numbers.push(t[2]);
            } else {
                numbers.extend(t.iter());
            }
            let j = impulses.0.get(k).copied().unwrap_or_default();
            numbers.extend(j.iter().take(D));
            let l = impulses.1.get(k).copied().unwrap_or_default();
            if D == 2 {
                numbers.push(l[2]);
            } else {
                numbers.extend(l.iter());
            }
            let mut line: Vec<String> = [time, step as f64, k as f64]
                .into_iter()
                .map(format_value)
                .collect();
            line.push(self.names.get(k).cloned().unwrap_or_else(|| k.to_string()));
            line.extend(numbers.into_iter().map(format_value));
            writeln!(self.out, "{}", line.join(",")).map_err(self.io())?;
        }
        Ok(())
    }

    /// Writes buffered rows to the file.
    pub fn flush(&mut self) -> Result<()> {
        self.out.flush().map_err(self.io())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_2d_and_3d_headers_have_one_column_per_component() {
        let c2 = body_columns(2);
        assert_eq!(c2.len(), 4 + 2 + 1 + 2 + 1 + 2 + 1 + 2 + 1);
        assert_eq!(c2.last().map(String::as_str), Some("angular_j"));
        assert_eq!(
            &c2[..7],
            &["time", "step", "body", "name", "x", "y", "angle"]
        );
        let c3 = body_columns(3);
        assert_eq!(c3.len(), 4 + 3 + 4 + 3 + 3 + 3 + 3 + 3 + 3);
        assert!(c3.contains(&"qw".to_string()) && c3.contains(&"torque_z".to_string()));
        assert_eq!(c3.last().map(String::as_str), Some("angular_j_z"));
    }
}
